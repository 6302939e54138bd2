//! Matching a simplified contour to a polygonal model by dynamic programming (Stria et al. 2014,
//! Sec. 3.2–3.3, Alg. 1, Eq. 5).
//!
//! A mapping sends model vertex v_m to polygon point p_{i_m} with i_1 < … < i_M in clockwise
//! order from a shift d, every other point to the segment s. Its energy (Eq. 5) is
//! `Σ_m V[i_m][m] + Σ_{unmatched} S[i]`, with `V[i][m] = −ln N(φ_i; μ_m, σ_m²)` and
//! `S[i] = −ln N(φ_i; π, π²/16)`.
//!
//! Each mapping is counted once by pinning v_1 to the shift's first point (Alg. 1 allows v_1
//! anywhere; its optimum is the same, since the shift that starts at v_1's point is also tried).
//! Per shift, the cost-to-go `G[t][m]` (best completion when v_m sits at position t) is Alg. 1 run
//! backwards; the running sums of S and a suffix minimum make each shift O(N·M), so all shifts
//! cost O(N²·M), below the paper's O(N³·M).
//!
//! Global conditions (towel height ≥ width, the shirts' sleeve ratio) cannot enter the
//! recursion. Since G is the exact cost-to-go, a best-first search over partial mappings with G
//! as its heuristic (A*) pops complete mappings in increasing energy: the first one that
//! satisfies the condition is the lowest-energy valid mapping, exactly. Unconstrained, it is the
//! DP optimum after M pops.
//!
//! The search can stop at an energy bound and go on later ([`MappingSearch`]), so that `auto`
//! ([`crate::category_ranking`]) searches each model only as far as its comparison needs.
//!
//! Cost: O(N²·M) for the tables, O(k·N·log) for the k mappings examined before a valid one.
//! The search is bounded by [`SearchLimits`]: at most [`SearchLimits::DEFAULT`]'s complete
//! mappings examined and 2²² search nodes created (32 bytes each in the heap, 8 in the arena:
//! 170 MB of nodes, up to twice that reserved as the vectors grow), whatever the polygon and
//! condition.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::polygonal_model::AngleDistribution;

/// When the search for a mapping that satisfies the condition gives up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchLimits {
    /// Complete mappings examined.
    pub max_mappings: usize,
    /// Partial mappings created (pushed on the heap).
    pub max_nodes: usize,
}

impl SearchLimits {
    pub const DEFAULT: Self = Self {
        max_mappings: 50_000,
        max_nodes: 1 << 22,
    };
}

/// Why no mapping was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchError {
    #[error(
        "the simplified contour has {points} points, fewer than the model's {vertices} vertices"
    )]
    TooFewPoints { points: usize, vertices: usize },
    #[error(
        "none of the {examined} lowest-energy mappings ({nodes} search nodes) satisfies the model's condition"
    )]
    NoValidMapping { examined: usize, nodes: usize },
}

/// The best mapping: the polygon point of each model vertex, and its energy (Eq. 5).
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    pub points: Vec<usize>,
    pub energy: f64,
}

/// The V matrix (row per point, column per vertex) and S vector of Alg. 1.
#[derive(Debug, Clone)]
pub struct CostTables {
    vertex: Vec<Vec<f64>>,
    segment: Vec<f64>,
}

impl CostTables {
    pub fn new(angles_rad: &[f64], vertices: &[AngleDistribution]) -> Self {
        Self {
            vertex: angles_rad
                .iter()
                .map(|&a| vertices.iter().map(|d| d.neg_log_density(a)).collect())
                .collect(),
            segment: angles_rad
                .iter()
                .map(|&a| AngleDistribution::SEGMENT.neg_log_density(a))
                .collect(),
        }
    }

    /// The energy of a mapping given as the point of each vertex (Eq. 5).
    pub fn energy(&self, points: &[usize]) -> f64 {
        let matched: f64 = points
            .iter()
            .enumerate()
            .map(|(m, &i)| self.vertex[i][m])
            .sum();
        let unmatched: f64 = (0..self.segment.len())
            .filter(|i| !points.contains(i))
            .map(|i| self.segment[i])
            .sum();
        matched + unmatched
    }
}

/// One shift's tables: point of each position, prefix sums of S, cost-to-go.
#[derive(Debug)]
struct Shift {
    start: usize,
    /// prefix[k] = Σ_{t < k} S at position t.
    prefix: Vec<f64>,
    /// to_go[t * M + m]: best completion given v_m at position t.
    to_go: Vec<f64>,
}

impl Shift {
    fn new(tables: &CostTables, start: usize) -> Self {
        let n = tables.segment.len();
        let m_count = tables.vertex[0].len();
        let point = |t: usize| (start + t) % n;
        let mut prefix = vec![0.0; n + 1];
        for t in 0..n {
            prefix[t + 1] = prefix[t] + tables.segment[point(t)];
        }
        let mut to_go = vec![f64::INFINITY; n * m_count];
        for t in 0..n {
            to_go[t * m_count + m_count - 1] = prefix[n] - prefix[t + 1];
        }
        for m in (0..m_count - 1).rev() {
            // suffix[u] = min over u' ≥ u of prefix[u'] + V[u'][m + 1] + G[u'][m + 1].
            let mut suffix = f64::INFINITY;
            for t in (0..n).rev() {
                let u = t + 1;
                if u < n {
                    let via =
                        prefix[u] + tables.vertex[point(u)][m + 1] + to_go[u * m_count + m + 1];
                    suffix = suffix.min(via);
                }
                to_go[t * m_count + m] = suffix - prefix[t + 1];
            }
        }
        Self {
            start,
            prefix,
            to_go,
        }
    }
}

/// A search node: a partial mapping whose last vertex `m` sits at position `t` of `shift`.
#[derive(Debug, Clone, Copy)]
struct Partial {
    priority: f64,
    cost: f64,
    shift: u32,
    t: u32,
    m: u32,
    parent: u32,
}

impl PartialEq for Partial {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Partial {}
impl PartialOrd for Partial {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Partial {
    /// Reversed, for a min-heap; ties broken by shift and position for determinism.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .priority
            .total_cmp(&self.priority)
            .then(other.shift.cmp(&self.shift))
            .then(other.t.cmp(&self.t))
            .then(other.m.cmp(&self.m))
    }
}

/// The lowest-energy mapping of the polygon's points (given by their inner angles, clockwise)
/// to the model's vertices (given by their angle distributions, clockwise) among those that
/// `accept` takes, searched within [`SearchLimits::DEFAULT`].
pub fn match_model(
    angles_rad: &[f64],
    vertices: &[AngleDistribution],
    accept: impl FnMut(&[usize]) -> bool,
) -> Result<Matching, MatchError> {
    match_model_within(angles_rad, vertices, accept, SearchLimits::DEFAULT)
}

/// [`match_model`] within the given limits.
pub fn match_model_within(
    angles_rad: &[f64],
    vertices: &[AngleDistribution],
    accept: impl FnMut(&[usize]) -> bool,
    limits: SearchLimits,
) -> Result<Matching, MatchError> {
    let found =
        MappingSearch::new(angles_rad, vertices, limits)?.next_accepted(accept, f64::INFINITY)?;
    Ok(found.expect("no energy exceeds infinity"))
}

/// The best-first search of the module doc, resumable: it yields the mappings `accept` takes
/// in increasing energy, each call stopping at an energy bound, so that a caller comparing
/// several models (`auto`) searches each only as far as the comparison needs.
#[derive(Debug)]
pub struct MappingSearch {
    tables: CostTables,
    shifts: Vec<Shift>,
    /// Expanded nodes: (parent, polygon point).
    arena: Vec<(u32, u32)>,
    heap: BinaryHeap<Partial>,
    examined: usize,
    nodes: usize,
    limits: SearchLimits,
    /// Set when a limit stopped the search.
    stopped: bool,
}

impl MappingSearch {
    /// The search over the mappings of the polygon's points (their inner angles, clockwise)
    /// to the model's vertices (their angle distributions, clockwise), within `limits`.
    pub fn new(
        angles_rad: &[f64],
        vertices: &[AngleDistribution],
        limits: SearchLimits,
    ) -> Result<Self, MatchError> {
        let (n, m_count) = (angles_rad.len(), vertices.len());
        if n < m_count || m_count == 0 {
            return Err(MatchError::TooFewPoints {
                points: n,
                vertices: m_count,
            });
        }
        let tables = CostTables::new(angles_rad, vertices);
        let shifts: Vec<Shift> = (0..n).map(|d| Shift::new(&tables, d)).collect();
        let heap: BinaryHeap<Partial> = shifts
            .iter()
            .enumerate()
            .map(|(d, shift)| {
                let cost = tables.vertex[d][0];
                Partial {
                    priority: cost + shift.to_go[0],
                    cost,
                    shift: d as u32,
                    t: 0,
                    m: 0,
                    parent: u32::MAX,
                }
            })
            .collect();
        Ok(Self {
            nodes: heap.len(),
            tables,
            shifts,
            arena: Vec::new(),
            heap,
            examined: 0,
            limits,
            stopped: false,
        })
    }

    /// The lowest energy of the mappings not yet yielded (exact: the cost-to-go is), `None`
    /// when none is left or a limit stopped the search.
    pub fn lower_bound(&self) -> Option<f64> {
        (!self.stopped)
            .then(|| self.heap.peek().map(|node| node.priority))
            .flatten()
    }

    /// The next lowest-energy mapping that `accept` takes, if its energy is at most
    /// `max_energy`: `Ok(None)` when every mapping left has more (the search can go on with a
    /// higher bound), an error when the mappings run out or a limit stops the search.
    pub fn next_accepted(
        &mut self,
        mut accept: impl FnMut(&[usize]) -> bool,
        max_energy: f64,
    ) -> Result<Option<Matching>, MatchError> {
        let n = self.tables.segment.len();
        let m_count = self.tables.vertex[0].len();
        while !self.stopped {
            let Some(top) = self.heap.peek() else { break };
            if top.priority > max_energy {
                return Ok(None);
            }
            let node = self.heap.pop().expect("peeked");
            let shift = &self.shifts[node.shift as usize];
            let point = (shift.start + node.t as usize) % n;
            let id = self.arena.len() as u32;
            self.arena.push((node.parent, point as u32));
            let m = node.m as usize;
            if m + 1 == m_count {
                let mut points = vec![0; m_count];
                let mut at = id;
                for slot in points.iter_mut().rev() {
                    let (parent, p) = self.arena[at as usize];
                    *slot = p as usize;
                    at = parent;
                }
                self.examined += 1;
                if accept(&points) {
                    return Ok(Some(Matching {
                        points,
                        energy: node.priority,
                    }));
                }
                self.stopped = self.examined >= self.limits.max_mappings;
                continue;
            }
            // Vertex m + 1 at position u; the M − 2 − m vertices after it need positions too.
            let t = node.t as usize;
            let last = n - (m_count - 1 - m);
            if self.nodes + (last - t) > self.limits.max_nodes {
                self.stopped = true;
                break;
            }
            self.nodes += last - t;
            for u in t + 1..=last {
                let p = (shift.start + u) % n;
                let cost = node.cost
                    + (shift.prefix[u] - shift.prefix[t + 1])
                    + self.tables.vertex[p][m + 1];
                self.heap.push(Partial {
                    priority: cost + shift.to_go[u * m_count + m + 1],
                    cost,
                    shift: node.shift,
                    t: u as u32,
                    m: (m + 1) as u32,
                    parent: id,
                });
            }
        }
        Err(MatchError::NoValidMapping {
            examined: self.examined,
            nodes: self.nodes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every proper mapping (Eq. 4): v_1 at any point, the rest at increasing cyclic offsets.
    fn all_mappings(n: usize, m: usize) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for first in 0..n {
            for bits in 0u32..(1 << (n - 1)) {
                if bits.count_ones() as usize != m - 1 {
                    continue;
                }
                let mut points = vec![first];
                points.extend(
                    (0..n - 1)
                        .filter(|k| bits >> k & 1 == 1)
                        .map(|k| (first + 1 + k) % n),
                );
                out.push(points);
            }
        }
        out
    }

    fn random_problem(
        rng: &mut ChaCha8Rng,
        n: usize,
        m: usize,
    ) -> (Vec<f64>, Vec<AngleDistribution>) {
        let angles = (0..n).map(|_| rng.random_range(0.3..6.0)).collect();
        let vertices = (0..m)
            .map(|_| {
                AngleDistribution::new(rng.random_range(0.5..5.5), rng.random_range(0.01..0.5))
                    .unwrap()
            })
            .collect();
        (angles, vertices)
    }

    #[test]
    fn an_unsatisfiable_condition_stops_at_the_search_limits() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // 40 points and 6 vertices: 40 · C(39, 5) ≈ 2.3·10⁷ mappings, none acceptable.
        let (angles, vertices) = random_problem(&mut rng, 40, 6);
        let mappings = SearchLimits {
            max_mappings: 300,
            max_nodes: usize::MAX,
        };
        let err = match_model_within(&angles, &vertices, |_| false, mappings).unwrap_err();
        assert!(
            matches!(err, MatchError::NoValidMapping { examined: 300, .. }),
            "{err}"
        );
        let nodes = SearchLimits {
            max_mappings: usize::MAX,
            max_nodes: 5_000,
        };
        let err = match_model_within(&angles, &vertices, |_| false, nodes).unwrap_err();
        let MatchError::NoValidMapping { nodes, .. } = err else {
            panic!("{err}");
        };
        // The 40 roots plus whole expansions of at most 39 children, stopping before the limit.
        assert!((5_000 - 39..=5_000).contains(&nodes), "{nodes}");
    }

    #[test]
    fn counts_every_proper_mapping_once() {
        // Eq. 4: N · C(N − 1, M − 1).
        assert_eq!(all_mappings(7, 3).len(), 7 * 15);
    }

    #[test]
    fn equals_brute_force_over_all_mappings() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for _ in 0..300 {
            let n = rng.random_range(1..=9);
            let m = rng.random_range(1..=n.min(5));
            let (angles, vertices) = random_problem(&mut rng, n, m);
            let tables = CostTables::new(&angles, &vertices);
            let brute = all_mappings(n, m)
                .iter()
                .map(|p| tables.energy(p))
                .fold(f64::INFINITY, f64::min);
            let ours = match_model(&angles, &vertices, |_| true).unwrap();
            assert!(
                (ours.energy - brute).abs() < 1e-9,
                "N={n} M={m}: {} vs {brute}",
                ours.energy
            );
            assert!((tables.energy(&ours.points) - ours.energy).abs() < 1e-9);
        }
    }

    #[test]
    fn a_condition_gives_the_lowest_energy_valid_mapping() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..200 {
            let n = rng.random_range(4..=9);
            let m = rng.random_range(2..=n.min(4));
            let (angles, vertices) = random_problem(&mut rng, n, m);
            let tables = CostTables::new(&angles, &vertices);
            // An arbitrary global condition: the cyclic gap from v_1 to v_2 is odd.
            let condition = |p: &[usize]| ((p[1] + n - p[0]) % n) % 2 == 1;
            let brute = all_mappings(n, m)
                .iter()
                .filter(|p| condition(p))
                .map(|p| tables.energy(p))
                .fold(f64::INFINITY, f64::min);
            let ours = match_model(&angles, &vertices, condition);
            if brute.is_infinite() {
                assert!(matches!(ours, Err(MatchError::NoValidMapping { .. })));
            } else {
                let ours = ours.unwrap();
                assert!(condition(&ours.points));
                assert!((ours.energy - brute).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_resumed_search_yields_the_valid_mappings_in_increasing_energy() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for trial in 0..100 {
            let n = rng.random_range(4..=8);
            let m = rng.random_range(2..=n.min(4));
            let (angles, vertices) = random_problem(&mut rng, n, m);
            let tables = CostTables::new(&angles, &vertices);
            let condition = |p: &[usize]| !(p[0] + p[1]).is_multiple_of(3);
            let mut brute: Vec<f64> = all_mappings(n, m)
                .iter()
                .filter(|p| condition(p))
                .map(|p| tables.energy(p))
                .collect();
            brute.sort_by(f64::total_cmp);
            // Bounds at random, each call resuming where the last stopped.
            let mut search = MappingSearch::new(&angles, &vertices, SearchLimits::DEFAULT).unwrap();
            let mut found = Vec::new();
            let mut bound = 0.0;
            loop {
                match search.next_accepted(condition, bound) {
                    Ok(Some(mapping)) => {
                        assert!(mapping.energy <= bound);
                        assert!(condition(&mapping.points));
                        found.push(mapping.energy);
                    }
                    Ok(None) => {
                        let left = search.lower_bound().expect("a mapping is left");
                        assert!(left > bound, "trial {trial}: {left} <= {bound}");
                        bound += rng.random_range(0.0..3.0);
                    }
                    Err(MatchError::NoValidMapping { .. }) => break,
                    Err(e) => panic!("{e}"),
                }
            }
            assert_eq!(found.len(), brute.len(), "trial {trial}");
            for (ours, theirs) in found.iter().zip(&brute) {
                assert!(
                    (ours - theirs).abs() < 1e-9,
                    "trial {trial}: {ours} vs {theirs}"
                );
            }
        }
    }

    #[test]
    fn shifting_the_contour_start_shifts_the_mapping() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let (angles, vertices) = random_problem(&mut rng, 20, 6);
        let base = match_model(&angles, &vertices, |_| true).unwrap();
        for shift in 1..20 {
            let rotated: Vec<f64> = (0..20).map(|i| angles[(i + shift) % 20]).collect();
            let r = match_model(&rotated, &vertices, |_| true).unwrap();
            let back: Vec<usize> = r.points.iter().map(|&p| (p + shift) % 20).collect();
            assert_eq!(back, base.points);
            assert!((r.energy - base.energy).abs() < 1e-9);
        }
    }

    #[test]
    fn too_few_points_is_an_error() {
        let d = AngleDistribution::SEGMENT;
        assert_eq!(
            match_model(&[1.0, 2.0], &[d, d, d], |_| true),
            Err(MatchError::TooFewPoints {
                points: 2,
                vertices: 3
            })
        );
    }
}
