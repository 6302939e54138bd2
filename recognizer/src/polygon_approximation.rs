//! Optimal polygonal approximation of a contour by dynamic programming (Perez and Vidal 1994;
//! Kolesnikov and Fränti 2007; Stria et al. 2014, Sec. 2.3, Fig. 3).
//!
//! Criterion: the sum over the original points of the **squared** Euclidean distance to the line
//! through the two approximation vertices that span them (the integral square error). The paper
//! says "sum of Euclidean distances"; the squared form is the one with an O(1) segment cost from
//! prefix sums of x, y, x², y², xy, which the paper's O(L²N) bound needs (its first author's
//! public `dp_poly` code uses it too). Repeated points (a spur's tip and back) are measured to the
//! point itself.
//!
//! - [`approximate_open_curve`]: exact. `D[n][i] = min_j D[n−1][j] + c(j, i)`, O(L²N).
//! - [`approximate_closed_curve`], the recognizer's method for the closed contour: **not exact**
//!   on a contour longer than [`MAX_COARSE_POINTS`] (every traced garment), for all requested N
//!   at once.
//!   1. Coarse: the contour is decimated to at most [`MAX_COARSE_POINTS`] points, every segment
//!      cost is tabulated once, and the open DP runs from one cycle-breaking start, the point
//!      farthest from the centroid (an extreme point of the shape, so a vertex of any good
//!      approximation: the choice Kolesnikov and Fränti recommend over an arbitrary start). The
//!      DP yields every N. Below [`MAX_COARSE_POINTS`] this is the whole method: the exact
//!      optimum among the polygons through that start.
//!   2. Fine, on the full contour: a window refinement (each vertex moves within a window around
//!      its position while the others are held, by an exact banded DP with one vertex pinned;
//!      the pinned vertex rotates until nothing moves), then relocation moves (beyond the
//!      paper: the vertex whose removal costs least moves to the best point of the segment where
//!      one more vertex gains most) and the window refinement in turn until the moves change
//!      nothing. The refinement recovers full-resolution precision; the moves recover vertices
//!      the coarse grid spent on a detail that the full-resolution optimum covers otherwise.
//!
//!   Its integral square error is above the exact optimum by a median 14 % (worst 59 %) on the
//!   paper scenario's 158 test contours, measured against [`exact_closed_curve`] by
//!   `harness/tests/polygon_gap.rs` (the README gives the command).
//!
//!   Cost: coarse O(C²) for the table plus O(C²·N) for the DP, C ≤ [`MAX_COARSE_POINTS`]; fine
//!   O(R·N·w²) a refinement with w the decimation step and R ≤ 8 rounds, and O(L + N²) for the
//!   first relocation move, then the changed segments' length plus O(N²) a move, at most N²
//!   moves a round and `POLISH_ROUNDS` (4) rounds. Memory is bounded whatever the contour length:
//!   the coarse table holds C·(C + 1) costs (≤ 0.8 MB), the DP layers (N + 1)·(C + 1) costs and
//!   back-pointers (≤ 0.25 MB for N ≤ [`MAX_VERTICES`]), the fine stage three copies of the
//!   contour and its prefix sums (≤ 0.2 KB a contour point) and one cached split a segment.
//! - [`exact_closed_curve`], the reference solver (tests and offline measurement only): the
//!   exact optimum, the minimum over cycle-breaking starts s of the exact open DP from s around
//!   to s, with the O(1) segment cost. Two bounds from an incumbent polygon of cost U (the
//!   production result) keep it exact while pruning:
//!   - *Line-fit bound.* A segment's cost sums the squared distances of its interior points to
//!     one line (or, for coincident end points, to a point, farther than the line through it),
//!     so it is at least the least such sum over all lines for any subset of its interior: the
//!     smaller eigenvalue of that subset's scatter matrix, from the same prefix sums, O(1). It
//!     grows as points are added.
//!   - *Spans.* A segment whose interior's bound exceeds U is in no polygon costing U or less;
//!     for each end point the longest admissible span follows by two pointers, O(L), and the
//!     DPs skip longer segments and states costing more than U.
//!   - *Vertex-forcing window.* Let W be the shortest run of consecutive points whose bound
//!     exceeds U. A polygon with no vertex in W has one segment whose interior contains W, so it
//!     costs more than U ≥ the optimum. Every optimal polygon therefore has a vertex in W, and
//!     the minimum over the starts in W is the optimum (all L starts if no run exceeds U).
//!
//!   The bound is lowered by 1e-12 of the raw second moments, above the rounding of the prefix
//!   sums. Cost O(|W|·N·Σ spans) ≤ O(L³N), memory O(L·N); on the paper's test contours (1350–4441
//!   points) |W| is 23–51 points and a contour takes 1–18 s.

/// A contour point in pixel coordinates.
pub type Point = [f64; 2];

/// Decimated length at which the coarse closed-curve DP runs.
pub const MAX_COARSE_POINTS: usize = 320;

/// The most vertices a closed-curve approximation may have. At most half of
/// [`MAX_COARSE_POINTS`] minus the rounding of the decimation, so every decimated contour keeps at
/// least two points a vertex.
pub const MAX_VERTICES: usize = 64;

/// Prefix sums over a point sequence for O(1) segment costs.
#[derive(Debug)]
struct SegmentCosts {
    points: Vec<Point>,
    /// Prefix sums of x, y, x², y², xy: entry k sums points 0..k.
    sums: Vec<[f64; 5]>,
}

impl SegmentCosts {
    fn new(points: Vec<Point>) -> Self {
        let mut sums = Vec::with_capacity(points.len() + 1);
        let mut acc = [0.0; 5];
        sums.push(acc);
        for p in &points {
            acc[0] += p[0];
            acc[1] += p[1];
            acc[2] += p[0] * p[0];
            acc[3] += p[1] * p[1];
            acc[4] += p[0] * p[1];
            sums.push(acc);
        }
        Self { points, sums }
    }

    /// Σ over a < k < b of the squared distance of point k to the line through points a and b.
    fn cost(&self, a: usize, b: usize) -> f64 {
        if b <= a + 1 {
            return 0.0;
        }
        let (pa, pb) = (self.points[a], self.points[b]);
        let (lo, hi) = (&self.sums[a + 1], &self.sums[b]);
        let n = (b - a - 1) as f64;
        let sx = hi[0] - lo[0];
        let sy = hi[1] - lo[1];
        let sxx = hi[2] - lo[2];
        let syy = hi[3] - lo[3];
        let sxy = hi[4] - lo[4];
        // u = x − x_a, v = y − y_a.
        let suu = sxx - 2.0 * pa[0] * sx + n * pa[0] * pa[0];
        let svv = syy - 2.0 * pa[1] * sy + n * pa[1] * pa[1];
        let suv = sxy - pa[0] * sy - pa[1] * sx + n * pa[0] * pa[1];
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let length2 = dx * dx + dy * dy;
        let cost = if length2 > 1e-12 {
            (dx * dx * svv - 2.0 * dx * dy * suv + dy * dy * suu) / length2
        } else {
            suu + svv
        };
        cost.max(0.0)
    }

    /// A lower bound on the cost of every segment whose interior holds the points strictly
    /// between a and b: their least sum of squared distances to any line (the smaller
    /// eigenvalue of their scatter matrix, total least squares), less a slack for rounding.
    /// A segment's cost sums squared distances to one line (or, for coincident end points, to a
    /// point, which is farther than the line through it), so it is at least this over any subset
    /// of its interior; the bound grows as points are added.
    fn line_fit_bound(&self, a: usize, b: usize) -> f64 {
        if b <= a + 3 {
            return 0.0;
        }
        let (lo, hi) = (&self.sums[a + 1], &self.sums[b]);
        let n = (b - a - 1) as f64;
        let sx = hi[0] - lo[0];
        let sy = hi[1] - lo[1];
        let sxx = hi[2] - lo[2];
        let syy = hi[3] - lo[3];
        let sxy = hi[4] - lo[4];
        let cxx = sxx - sx * sx / n;
        let cyy = syy - sy * sy / n;
        let cxy = sxy - sx * sy / n;
        let smaller_eigenvalue =
            0.5 * (cxx + cyy) - (0.25 * (cxx - cyy).powi(2) + cxy * cxy).sqrt();
        // The centred moments and the segment costs lose about 1e-16 of the raw moments.
        smaller_eigenvalue - 1e-12 * (sxx + syy)
    }
}

/// An approximation: vertex indices into the curve, in curve order, and its total cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Approximation {
    pub indices: Vec<usize>,
    pub cost: f64,
}

/// DP tables of the open-curve problem for every vertex count up to `max_vertices`.
struct Layers {
    /// best[n − 1][i]: cost of approximating points 0..=i with n vertices, the last at i.
    best: Vec<Vec<f64>>,
    back: Vec<Vec<u32>>,
}

/// The open-curve DP over `len` points for every vertex count up to `max_vertices`, the first
/// vertex at point 0. The predecessor of a vertex at i ranges over `earliest_predecessor(i)..i`,
/// and states costing more than `upper_bound` are dropped; `|_| 0` and infinity give the full DP.
fn dp_layers(
    len: usize,
    max_vertices: usize,
    earliest_predecessor: impl Fn(usize) -> usize,
    upper_bound: f64,
    cost: impl Fn(usize, usize) -> f64,
) -> Layers {
    let mut best = vec![vec![f64::INFINITY; len]; max_vertices];
    let mut back = vec![vec![u32::MAX; len]; max_vertices];
    best[0][0] = 0.0;
    for n in 1..max_vertices {
        let (done, rest) = best.split_at_mut(n);
        let previous = &done[n - 1];
        let current = &mut rest[0];
        for i in n..len {
            let mut min = f64::INFINITY;
            let mut arg = u32::MAX;
            // A dropped predecessor is infinite, so it never wins.
            for j in earliest_predecessor(i).max(n - 1)..i {
                let candidate = previous[j] + cost(j, i);
                if candidate < min {
                    min = candidate;
                    arg = j as u32;
                }
            }
            if min <= upper_bound {
                current[i] = min;
                back[n][i] = arg;
            }
        }
    }
    Layers { best, back }
}

impl Layers {
    fn backtrack(&self, vertices: usize, end: usize) -> Approximation {
        let mut indices = vec![end];
        let mut i = end;
        for n in (1..vertices).rev() {
            i = self.back[n][i] as usize;
            indices.push(i);
        }
        indices.reverse();
        Approximation {
            indices,
            cost: self.best[vertices - 1][end],
        }
    }
}

/// The exact optimal approximation of an open curve by `vertices` of its points, including both
/// end points; `None` unless 2 ≤ vertices ≤ points.len().
pub fn approximate_open_curve(points: &[Point], vertices: usize) -> Option<Approximation> {
    if vertices < 2 || vertices > points.len() {
        return None;
    }
    let costs = SegmentCosts::new(points.to_vec());
    let layers = dp_layers(
        points.len(),
        vertices,
        |_| 0,
        f64::INFINITY,
        |a, b| costs.cost(a, b),
    );
    Some(layers.backtrack(vertices, points.len() - 1))
}

/// The cost of a closed polygon through the given (cyclically increasing) contour indices.
pub fn closed_cost(points: &[Point], indices: &[usize]) -> f64 {
    let len = points.len();
    let costs = SegmentCosts::new(points.iter().chain(points).copied().collect());
    (0..indices.len())
        .map(|k| {
            let a = indices[k];
            let mut b = indices[(k + 1) % indices.len()];
            if b <= a {
                b += len;
            }
            costs.cost(a, b)
        })
        .sum()
}

/// Approximations of a closed contour by each of `vertex_counts` vertices (each at least 3, at
/// most [`MAX_VERTICES`] and at most the contour length), indices sorted increasingly; `None`
/// otherwise. See the module doc.
pub fn approximate_closed_curve(
    points: &[Point],
    vertex_counts: &[usize],
) -> Option<Vec<Approximation>> {
    let len = points.len();
    let max_vertices = *vertex_counts.iter().max()?;
    if vertex_counts.iter().any(|&n| n < 3) || max_vertices > len.min(MAX_VERTICES) {
        return None;
    }
    // A contour longer than MAX_COARSE_POINTS decimates to more than MAX_COARSE_POINTS / 2 ≥
    // 2·MAX_VERTICES points, so the coarse DP always has room for every vertex.
    let step = len.div_ceil(MAX_COARSE_POINTS).max(1);
    let coarse: Vec<Point> = points.iter().step_by(step).copied().collect();
    let coarse_len = coarse.len();

    // Every segment's cost once, by end point and span: ending[e * (C + 1) + k] is the cost of
    // the segment that ends at coarse point e and starts k points before it (cyclically).
    let doubled = SegmentCosts::new(coarse.iter().chain(&coarse).copied().collect());
    let stride = coarse_len + 1;
    let mut ending = vec![0.0; coarse_len * stride];
    for e in 0..coarse_len {
        for k in 1..=coarse_len {
            ending[e * stride + k] = doubled.cost(e + coarse_len - k, e + coarse_len);
        }
    }
    let start = farthest_from_centroid(&coarse);
    let layers = dp_layers(
        coarse_len + 1,
        max_vertices + 1,
        |_| 0,
        f64::INFINITY,
        |j, i| ending[((start + i) % coarse_len) * stride + (i - j)],
    );
    let fine = SegmentCosts::new(points.iter().chain(points).chain(points).copied().collect());
    Some(
        vertex_counts
            .iter()
            .map(|&n| {
                let open = layers.backtrack(n + 1, coarse_len);
                let mut indices: Vec<usize> = open.indices[..n]
                    .iter()
                    .map(|&k| ((start + k) % coarse_len) * step)
                    .collect();
                indices.sort_unstable();
                let indices = if step > 1 {
                    polish(&fine, len, indices, step)
                } else {
                    indices
                };
                let cost = closed_cost(points, &indices);
                Approximation { indices, cost }
            })
            .collect(),
    )
}

/// The exact closed-curve optimum found by [`exact_closed_curve`].
#[derive(Debug, Clone, PartialEq)]
pub struct ExactClosedCurve {
    pub approximation: Approximation,
    /// Cycle-breaking starts whose open DP ran: the points of the vertex-forcing window, or
    /// every contour point when no window forces a vertex.
    pub starts_searched: usize,
}

/// The reference solver: the exact optimum of the closed-curve problem, the `vertices`-gon on
/// contour points with the least integral square error; `None` unless 3 ≤ vertices ≤ the
/// contour length. Used by the tests and the offline gap measurement
/// (`harness/tests/polygon_gap.rs`), not by the recognizer. See the module doc for the method
/// and the argument that its pruning keeps the optimum.
pub fn exact_closed_curve(points: &[Point], vertices: usize) -> Option<ExactClosedCurve> {
    let len = points.len();
    if vertices < 3 || vertices > len {
        return None;
    }
    let costs = SegmentCosts::new(points.iter().chain(points).copied().collect());
    let unbounded = vec![len; len];
    let mut incumbent = match approximate_closed_curve(points, &[vertices]) {
        Some(mut production) => production.swap_remove(0),
        None => open_from_start(&costs, len, vertices, 0, &unbounded, f64::INFINITY)
            .expect("an unbounded search finds a polygon"),
    };
    let spans = longest_admissible_spans(&costs, len, incumbent.cost);
    let starts = vertex_forcing_window(&spans).unwrap_or_else(|| (0..len).collect());
    for &start in &starts {
        if let Some(better) = open_from_start(&costs, len, vertices, start, &spans, incumbent.cost)
            && better.cost < incumbent.cost
        {
            incumbent = better;
        }
    }
    Some(ExactClosedCurve {
        approximation: incumbent,
        starts_searched: starts.len(),
    })
}

/// For each contour point e, the longest span k (at most len − 1) of a segment ending at e whose
/// interior, the k − 1 points before e, may still fit a line within `upper_bound`; every longer
/// segment ending at e costs more. Two pointers over the doubled contour, O(L): the first
/// admissible interior point only moves forward as the end does, since the bound grows with the
/// interior.
fn longest_admissible_spans(costs: &SegmentCosts, len: usize, upper_bound: f64) -> Vec<usize> {
    let mut spans = Vec::with_capacity(len);
    // The segment's first vertex, in the doubled contour.
    let mut first = 0;
    for end in len..2 * len {
        first = first.max(end + 1 - len);
        while first + 1 < end && costs.line_fit_bound(first, end) > upper_bound {
            first += 1;
        }
        spans.push(end - first);
    }
    spans
}

/// The shortest run of consecutive contour points that fits no line within the bound `spans`
/// was computed for (the interior of the shortest segment that [`longest_admissible_spans`]
/// rules out), in contour order; `None` if every segment is admissible. Every polygon that
/// costs no more than the bound has a vertex among them.
fn vertex_forcing_window(spans: &[usize]) -> Option<Vec<usize>> {
    let len = spans.len();
    let end = (0..len)
        .filter(|&e| spans[e] < len - 1)
        .min_by_key(|&e| (spans[e], e))?;
    Some(
        (1..=spans[end])
            .rev()
            .map(|k| (end + len - k) % len)
            .collect(),
    )
}

/// The exact open DP from one cycle-breaking start: the best closed `vertices`-gon through
/// contour point `start`, with segments no longer than `spans` allows and cost at most
/// `upper_bound`; `None` if none costs that little. `costs` is over the doubled contour.
fn open_from_start(
    costs: &SegmentCosts,
    len: usize,
    vertices: usize,
    start: usize,
    spans: &[usize],
    upper_bound: f64,
) -> Option<Approximation> {
    let layers = dp_layers(
        len + 1,
        vertices + 1,
        |i| i.saturating_sub(spans[(start + i) % len]),
        upper_bound,
        |j, i| costs.cost(start + j, start + i),
    );
    if !layers.best[vertices][len].is_finite() {
        return None;
    }
    let open = layers.backtrack(vertices + 1, len);
    let mut indices: Vec<usize> = open.indices[..vertices]
        .iter()
        .map(|&k| (start + k) % len)
        .collect();
    indices.sort_unstable();
    Some(Approximation {
        indices,
        cost: open.cost,
    })
}

/// The approximation with every run of vertices joined by edges shorter than `min_edge_px`
/// merged into its middle vertex (beyond the paper). The optimal approximation often spends two
/// or three close vertices on one rounded or cut-off corner; each then shows part of the
/// corner's turn, which no model distribution expects, and a model could map two of its
/// vertices onto one corner. Indices stay sorted; an approximation whose edges are all short is
/// returned as it is.
pub fn merge_close_vertices(points: &[Point], indices: &[usize], min_edge_px: f64) -> Vec<usize> {
    let n = indices.len();
    let long = |k: usize| {
        let (a, b) = (points[indices[k]], points[indices[(k + 1) % n]]);
        (a[0] - b[0]).hypot(a[1] - b[1]) >= min_edge_px
    };
    // Start right after a long edge, so that no run wraps around.
    let Some(first_long) = (0..n).find(|&k| long(k)) else {
        return indices.to_vec();
    };
    let mut merged = Vec::with_capacity(n);
    let mut run = Vec::new();
    for step in 1..=n {
        let k = (first_long + step) % n;
        run.push(indices[k]);
        if long(k) {
            merged.push(run[run.len() / 2]);
            run.clear();
        }
    }
    merged.sort_unstable();
    merged
}

/// The point farthest from the centroid (the first on ties), the cycle-breaking start: an
/// extreme point of the shape, so a vertex of any good approximation (the choice Kolesnikov
/// and Fränti recommend over an arbitrary start).
fn farthest_from_centroid(points: &[Point]) -> usize {
    let n = points.len() as f64;
    let centroid = [
        points.iter().map(|p| p[0]).sum::<f64>() / n,
        points.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    let d2 = |p: Point| (p[0] - centroid[0]).powi(2) + (p[1] - centroid[1]).powi(2);
    (0..points.len())
        .max_by(|&a, &b| d2(points[a]).total_cmp(&d2(points[b])).then(b.cmp(&a)))
        .expect("non-empty")
}

/// Rounds of relocation moves, each followed by the window refinement, at most.
const POLISH_ROUNDS: usize = 4;

/// The full-resolution stage: the window refinement of the coarse polygon, then relocation
/// moves and the window refinement in turn until the moves change nothing.
fn polish(costs: &SegmentCosts, len: usize, coarse: Vec<usize>, step: usize) -> Vec<usize> {
    let mut indices = refine_in_windows(costs, len, coarse, step);
    for _ in 0..POLISH_ROUNDS {
        let relocated = relocate_vertices(costs, len, indices.clone());
        if relocated == indices {
            break;
        }
        indices = refine_in_windows(costs, len, relocated, step);
    }
    indices
}

/// The best point at which to split one segment: the cost it saves and the point.
#[derive(Debug, Clone, Copy)]
struct Split {
    cost: f64,
    gain: f64,
    point: usize,
}

/// The segment between unwrapped positions a < b and its best split.
fn best_split(costs: &SegmentCosts, len: usize, a: usize, b: usize) -> Split {
    let cost = costs.cost(a, b);
    let (gain, point) = (a + 1..b)
        .map(|p| (cost - costs.cost(a, p) - costs.cost(p, b), p % len))
        .fold((f64::NEG_INFINITY, usize::MAX), |best, c| {
            if c.0 > best.0 { c } else { best }
        });
    Split { cost, gain, point }
}

/// Relocation moves on the full contour (beyond the paper) until none lowers the cost: the
/// vertex whose removal costs least moves to the best point of the segment where one more
/// vertex gains most, whenever the gain exceeds the loss. The window refinement only moves
/// vertices within a few decimation steps, so it keeps a vertex the coarse grid spent on a
/// detail that the full-resolution optimum covers otherwise; this moves it to where it pays.
/// Segments beside the removed vertex are not candidates (moving a vertex within its own two
/// segments is the window refinement's job). Splits are cached by segment, so a move costs the
/// length of the three segments it changes plus O(N²); at most N² moves.
fn relocate_vertices(costs: &SegmentCosts, len: usize, mut indices: Vec<usize>) -> Vec<usize> {
    let n = indices.len();
    let mut splits: std::collections::HashMap<(usize, usize), Split> =
        std::collections::HashMap::new();
    for _ in 0..n * n {
        // Vertex k at unwrapped position at(k) in the tripled contour, increasing over 0..=n.
        let at = |k: usize| indices[k % n] + len * (1 + k / n);
        let segments: Vec<Split> = (0..n)
            .map(|k| {
                *splits
                    .entry((indices[k], indices[(k + 1) % n]))
                    .or_insert_with(|| best_split(costs, len, at(k), at(k + 1)))
            })
            .collect();
        let total: f64 = segments.iter().map(|s| s.cost).sum();
        let mut best = (-1e-12 * total.max(1.0), usize::MAX, usize::MAX);
        for r in 0..n {
            let previous = (r + n - 1) % n;
            let loss = costs.cost(at(r + n - 1) - len, at(r + 1))
                - segments[previous].cost
                - segments[r].cost;
            for (s, split) in segments.iter().enumerate() {
                if s != r && s != previous && loss - split.gain < best.0 {
                    best = (loss - split.gain, r, s);
                }
            }
        }
        let (_, removed, split) = best;
        if removed == usize::MAX {
            break;
        }
        indices[removed] = segments[split].point;
        indices.sort_unstable();
    }
    indices
}

/// Local refinement on the full contour: each round pins one vertex and moves every other one
/// within ±`window` of its position by an exact banded DP (positions strictly increasing).
fn refine_in_windows(
    costs: &SegmentCosts,
    len: usize,
    mut indices: Vec<usize>,
    step: usize,
) -> Vec<usize> {
    let n = indices.len();
    let window = step.div_ceil(2) + 1;
    // Unwrapped positions in the tripled sequence: index + len, increasing from the first.
    let mut pins = [0, n / 2, n / 4, 3 * n / 4].into_iter().cycle();
    let mut quiet_rounds = 0;
    for _ in 0..8 {
        let pin = pins.next().expect("cycle");
        let before = indices.clone();
        // Rotate so that the pinned vertex comes first, at position base.
        let order: Vec<usize> = (0..n).map(|k| indices[(pin + k) % n]).collect();
        let base = order[0] + len;
        let unwrapped: Vec<usize> = order
            .iter()
            .map(|&i| {
                if i + len >= base {
                    i + len
                } else {
                    i + 2 * len
                }
            })
            .collect();
        let end = base + len;
        // candidates[k]: positions allowed for vertex k (k = 0 is pinned).
        let candidates: Vec<Vec<usize>> = unwrapped
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                if k == 0 {
                    vec![p]
                } else {
                    (p.saturating_sub(window).max(base + 1)..=(p + window).min(end - 1)).collect()
                }
            })
            .collect();
        let mut cost: Vec<Vec<f64>> = candidates
            .iter()
            .map(|c| vec![f64::INFINITY; c.len()])
            .collect();
        let mut back: Vec<Vec<usize>> = candidates
            .iter()
            .map(|c| vec![usize::MAX; c.len()])
            .collect();
        cost[0][0] = 0.0;
        for k in 1..n {
            for (ci, &p) in candidates[k].iter().enumerate() {
                for (pi, &q) in candidates[k - 1].iter().enumerate() {
                    if q >= p || cost[k - 1][pi].is_infinite() {
                        continue;
                    }
                    let c = cost[k - 1][pi] + costs.cost(q, p);
                    if c < cost[k][ci] {
                        cost[k][ci] = c;
                        back[k][ci] = pi;
                    }
                }
            }
        }
        let Some((mut ci, _)) = candidates[n - 1]
            .iter()
            .enumerate()
            .map(|(ci, &p)| (ci, cost[n - 1][ci] + costs.cost(p, end)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            break;
        };
        if cost[n - 1][ci].is_infinite() {
            break;
        }
        let mut chosen = vec![0; n];
        for k in (1..n).rev() {
            chosen[k] = candidates[k][ci] % len;
            ci = back[k][ci];
        }
        chosen[0] = order[0];
        chosen.sort_unstable();
        indices = chosen;
        if indices == before {
            quiet_rounds += 1;
            if quiet_rounds >= 2 {
                break;
            }
        } else {
            quiet_rounds = 0;
        }
    }
    indices
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Direct point-to-line distances, no prefix sums.
    fn direct_cost(points: &[Point], a: usize, b: usize) -> f64 {
        let (pa, pb) = (points[a], points[b]);
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let l = (dx * dx + dy * dy).sqrt();
        (a + 1..b)
            .map(|k| {
                let (u, v) = (points[k][0] - pa[0], points[k][1] - pa[1]);
                if l > 1e-9 {
                    ((dx * v - dy * u) / l).powi(2)
                } else {
                    u * u + v * v
                }
            })
            .sum()
    }

    fn exhaustive(points: &[Point], vertices: usize) -> f64 {
        let l = points.len();
        let inner = l - 2;
        let mut best = f64::INFINITY;
        for bits in 0u32..(1 << inner) {
            if bits.count_ones() as usize != vertices - 2 {
                continue;
            }
            let mut idx = vec![0];
            idx.extend((0..inner).filter(|k| bits >> k & 1 == 1).map(|k| k + 1));
            idx.push(l - 1);
            let c: f64 = idx
                .windows(2)
                .map(|w| direct_cost(points, w[0], w[1]))
                .sum();
            best = best.min(c);
        }
        best
    }

    #[test]
    fn open_curve_equals_exhaustive_search() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        for _ in 0..200 {
            let l = rng.random_range(2..=14);
            let mut p = [0.0, 0.0];
            let points: Vec<Point> = (0..l)
                .map(|_| {
                    p = [
                        p[0] + rng.random_range(-3.0..5.0),
                        p[1] + rng.random_range(-4.0..4.0),
                    ];
                    p
                })
                .collect();
            for vertices in 2..=l {
                let dp = approximate_open_curve(&points, vertices).unwrap();
                let truth = exhaustive(&points, vertices);
                assert!(
                    (dp.cost - truth).abs() < 1e-7 * truth.max(1.0),
                    "L={l} N={vertices}: {} vs {truth}",
                    dp.cost
                );
                let recomputed: f64 = dp
                    .indices
                    .windows(2)
                    .map(|w| direct_cost(&points, w[0], w[1]))
                    .sum();
                assert!((recomputed - dp.cost).abs() < 1e-7 * truth.max(1.0));
                assert_eq!(dp.indices.len(), vertices);
                assert_eq!((dp.indices[0], *dp.indices.last().unwrap()), (0, l - 1));
            }
        }
        assert!(approximate_open_curve(&[[0.0, 0.0]], 2).is_none());
    }

    /// Integer points along the edges of a polygon, like a traced contour.
    fn dense_polygon(corners: &[Point], spacing: f64) -> (Vec<Point>, Vec<usize>) {
        let mut points = Vec::new();
        let mut corner_indices = Vec::new();
        for k in 0..corners.len() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            corner_indices.push(points.len());
            let steps = (((b[0] - a[0]).hypot(b[1] - a[1])) / spacing).ceil() as usize;
            for s in 0..steps {
                let t = s as f64 / steps as f64;
                points.push([
                    (a[0] + t * (b[0] - a[0])).round(),
                    (a[1] + t * (b[1] - a[1])).round(),
                ]);
            }
        }
        (points, corner_indices)
    }

    #[test]
    fn relocation_moves_a_wasted_vertex_to_the_missing_corner() {
        // A 100×60 rectangle traced at 1 px: three corners plus two vertices side by side on
        // the bottom edge; the second of those belongs on the fourth corner.
        let corners: Vec<Point> = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]];
        let (points, truth) = dense_polygon(&corners, 1.0);
        let len = points.len();
        let costs = SegmentCosts::new(
            points
                .iter()
                .chain(&points)
                .chain(&points)
                .copied()
                .collect(),
        );
        let wasted = vec![truth[0], truth[1], truth[2], truth[2] + 40, truth[2] + 41];
        let relocated = relocate_vertices(&costs, len, wasted.clone());
        assert!(closed_cost(&points, &relocated) < closed_cost(&points, &wasted));
        let mut expected = vec![truth[0], truth[1], truth[2], truth[3]];
        expected.push(
            relocated
                .iter()
                .copied()
                .find(|i| !expected.contains(i))
                .unwrap(),
        );
        expected.sort_unstable();
        assert_eq!(relocated, expected);
        // The corners alone admit no improving move.
        let square = vec![truth[0], truth[1], truth[2], truth[3]];
        assert_eq!(relocate_vertices(&costs, len, square.clone()), square);
    }

    #[test]
    fn close_vertices_merge_into_their_middle_one() {
        // A square with its top-right corner cut by three vertices 2 px apart.
        let points: Vec<Point> = vec![
            [0.0, 0.0],
            [50.0, 0.0],
            [97.0, 0.0],
            [99.0, 1.0],
            [100.0, 3.0],
            [100.0, 50.0],
            [100.0, 100.0],
            [0.0, 100.0],
        ];
        let indices = vec![0, 2, 3, 4, 6, 7];
        assert_eq!(
            merge_close_vertices(&points, &indices, 10.0),
            vec![0, 3, 6, 7]
        );
        assert_eq!(merge_close_vertices(&points, &indices, 0.0), indices);
        // A run across the start of the list merges too.
        let rotated = vec![3, 4, 6, 7, 0, 2];
        let mut sorted = rotated.clone();
        sorted.sort_unstable();
        assert_eq!(
            merge_close_vertices(&points, &sorted, 10.0),
            vec![0, 3, 6, 7]
        );
    }

    #[test]
    fn closed_curve_recovers_the_corners_of_a_long_polygonal_contour() {
        // A shirt-like 10-gon of ~3000 points: decimated, then refined at full resolution.
        let corners: Vec<Point> = vec![
            [400.0, 100.0],
            [600.0, 100.0],
            [900.0, 300.0],
            [820.0, 420.0],
            [640.0, 330.0],
            [650.0, 800.0],
            [350.0, 800.0],
            [360.0, 330.0],
            [180.0, 420.0],
            [100.0, 300.0],
        ];
        let (points, truth) = dense_polygon(&corners, 1.0);
        assert!(points.len() > 2 * MAX_COARSE_POINTS);
        let result = &approximate_closed_curve(&points, &[10]).unwrap()[0];
        let mut found: Vec<usize> = result.indices.clone();
        found.sort_unstable();
        for (&f, &t) in found.iter().zip(&truth) {
            let (a, b) = (points[f], points[t]);
            assert!(
                (a[0] - b[0]).hypot(a[1] - b[1]) <= 1.5,
                "{a:?} vs corner {b:?}"
            );
        }
        assert!(
            result.cost < 0.5 * points.len() as f64,
            "cost {}",
            result.cost
        );
    }

    /// A random closed curve of `len` points: an integer random walk (with repeated points and
    /// collinear runs, like a traced contour) or a noisy circle.
    fn random_closed_curve(rng: &mut ChaCha8Rng, len: usize) -> Vec<Point> {
        if rng.random_bool(0.5) {
            let mut p = [0.0, 0.0];
            (0..len)
                .map(|_| {
                    p = [
                        p[0] + f64::from(rng.random_range(-2..=3)),
                        p[1] + f64::from(rng.random_range(-2..=2)),
                    ];
                    p
                })
                .collect()
        } else {
            (0..len)
                .map(|k| {
                    let t = k as f64 / len as f64 * std::f64::consts::TAU;
                    let r = 50.0 + rng.random_range(-8.0..8.0);
                    [r * t.cos(), r * t.sin()]
                })
                .collect()
        }
    }

    /// The least closed cost by direct distances over every vertex subset that `keep` accepts,
    /// by vertex count (entry n; infinite where no subset of n points is accepted).
    fn brute_force_closed(points: &[Point], keep: impl Fn(&[usize]) -> bool) -> Vec<f64> {
        let l = points.len();
        let doubled: Vec<Point> = points.iter().chain(points).copied().collect();
        let segment: Vec<Vec<f64>> = (0..l)
            .map(|a| {
                (0..l)
                    .map(|b| direct_cost(&doubled, a, if b > a { b } else { b + l }))
                    .collect()
            })
            .collect();
        let mut best = vec![f64::INFINITY; l + 1];
        for bits in 1u32..(1 << l) {
            let indices: Vec<usize> = (0..l).filter(|k| bits >> k & 1 == 1).collect();
            if indices.len() < 3 || !keep(&indices) {
                continue;
            }
            let n = indices.len();
            let cost: f64 = (0..n)
                .map(|k| segment[indices[k]][indices[(k + 1) % n]])
                .sum();
            best[n] = best[n].min(cost);
        }
        best
    }

    fn assert_valid_polygon(points: &[Point], a: &Approximation, vertices: usize) {
        assert_eq!(a.indices.len(), vertices);
        assert!(a.indices.windows(2).all(|w| w[0] < w[1]), "{:?}", a.indices);
        assert!(a.indices.iter().all(|&i| i < points.len()));
        let recomputed = closed_cost(points, &a.indices);
        assert!(
            (recomputed - a.cost).abs() <= 1e-9 * a.cost.max(1.0),
            "reported {} vs closed_cost {recomputed}",
            a.cost
        );
    }

    #[test]
    fn exact_closed_curve_equals_brute_force_enumeration() {
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        for round in 0..42 {
            // Every length from 3 to 16 three times.
            let l = 3 + round % 14;
            let points = random_closed_curve(&mut rng, l);
            let truth = brute_force_closed(&points, |_| true);
            for vertices in 3..=l {
                let exact = exact_closed_curve(&points, vertices).unwrap();
                assert_valid_polygon(&points, &exact.approximation, vertices);
                let (found, best) = (exact.approximation.cost, truth[vertices]);
                assert!(
                    (found - best).abs() <= 1e-7 * best.max(1.0),
                    "L={l} N={vertices}: {found} vs brute force {best}"
                );
            }
            assert!(exact_closed_curve(&points, 2).is_none());
            assert!(exact_closed_curve(&points, l + 1).is_none());
        }
    }

    #[test]
    fn exact_closed_curve_prunes_starts_and_keeps_the_optimum_over_every_start() {
        // Longer curves, where the vertex-forcing window and the span limits bite: the optimum
        // over every cycle-breaking start by the unpruned open DP is the truth.
        let mut rng = ChaCha8Rng::seed_from_u64(61);
        let (mut searched, mut points_total) = (0, 0);
        for _ in 0..12 {
            let l = rng.random_range(40..=160);
            let points = random_closed_curve(&mut rng, l);
            let vertices = rng.random_range(3..=20);
            let exact = exact_closed_curve(&points, vertices).unwrap();
            assert_valid_polygon(&points, &exact.approximation, vertices);
            let truth = (0..l)
                .map(|s| {
                    let rotated: Vec<Point> = (0..=l).map(|k| points[(s + k) % l]).collect();
                    approximate_open_curve(&rotated, vertices + 1).unwrap().cost
                })
                .fold(f64::INFINITY, f64::min);
            let found = exact.approximation.cost;
            assert!(
                (found - truth).abs() <= 1e-7 * truth.max(1.0),
                "L={l} N={vertices}: {found} vs {truth}"
            );
            searched += exact.starts_searched;
            points_total += l;
        }
        assert!(
            2 * searched < points_total,
            "{searched} starts of {points_total}"
        );
    }

    #[test]
    fn every_polygon_within_the_bound_has_a_vertex_in_the_forcing_window() {
        // The pruning lemma against brute force: with a bound at or above the production cost,
        // every polygon of any vertex count that costs no more has a vertex in the window, and
        // the window's points fit no line within the bound.
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut windows = 0;
        for round in 0..42 {
            let l = 6 + round % 11;
            let points = random_closed_curve(&mut rng, l);
            let vertices = rng.random_range(3..=l / 2);
            let bound = approximate_closed_curve(&points, &[vertices]).unwrap()[0].cost
                * rng.random_range(1.0..3.0);
            let costs = SegmentCosts::new(points.iter().chain(&points).copied().collect());
            let Some(window) = vertex_forcing_window(&longest_admissible_spans(&costs, l, bound))
            else {
                continue;
            };
            windows += 1;
            let first = window[0];
            assert!(
                window
                    .iter()
                    .enumerate()
                    .all(|(k, &p)| p == (first + k) % l)
            );
            // The window as the interior of a segment of the doubled contour.
            let before = if first == 0 { l - 1 } else { first - 1 };
            let fit = costs.line_fit_bound(before, before + window.len() + 1);
            assert!(
                fit > bound,
                "window {window:?} fits a line at {fit} ≤ {bound}"
            );
            let missing = brute_force_closed(&points, |indices| {
                !indices.iter().any(|i| window.contains(i))
            });
            let cheapest = missing.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                cheapest > bound,
                "L={l}: a polygon avoiding {window:?} costs {cheapest} ≤ {bound}"
            );
        }
        assert!(windows > 20, "{windows} curves with a window");
    }

    #[test]
    fn undecimated_closed_curve_is_the_optimum_through_its_start() {
        // Below MAX_COARSE_POINTS nothing is decimated or polished: the result is the exact
        // optimum among polygons through the point farthest from the centroid. That is not the
        // global optimum on every curve; the brute force restricted to those polygons is the
        // truth.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for round in 0..42 {
            let l = 3 + round % 14;
            let points = random_closed_curve(&mut rng, l);
            let start = farthest_from_centroid(&points);
            let truth = brute_force_closed(&points, |indices| indices.contains(&start));
            let counts: Vec<usize> = (3..=l).collect();
            let results = approximate_closed_curve(&points, &counts).unwrap();
            for (result, &vertices) in results.iter().zip(&counts) {
                assert_valid_polygon(&points, result, vertices);
                let best = truth[vertices];
                assert!(
                    (result.cost - best).abs() <= 1e-7 * best.max(1.0),
                    "L={l} N={vertices}: {} vs {best}",
                    result.cost
                );
            }
        }
    }

    #[test]
    fn closed_curve_reports_the_cost_of_its_polygon() {
        // Short curves (one DP) and long ones (decimated, then refined at full resolution).
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..40 {
            let l = rng.random_range(3..=2500);
            let points = random_closed_curve(&mut rng, l);
            let counts: Vec<usize> = (0..rng.random_range(1..=4))
                .map(|_| rng.random_range(3..=l.min(MAX_VERTICES)))
                .collect();
            let results = approximate_closed_curve(&points, &counts).unwrap();
            assert_eq!(results.len(), counts.len());
            for (result, &vertices) in results.iter().zip(&counts) {
                assert_valid_polygon(&points, result, vertices);
            }
        }
        assert!(approximate_closed_curve(&[[0.0, 0.0]; 100], &[MAX_VERTICES + 1]).is_none());
        assert!(approximate_closed_curve(&[[0.0, 0.0]; 100], &[2]).is_none());
    }
}
