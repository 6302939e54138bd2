//! Boykov–Kolmogorov maximum flow / minimum s–t cut (Boykov and Kolmogorov, "An experimental
//! comparison of min-cut/max-flow algorithms for energy minimization in vision", PAMI 2004), the
//! solver GrabCut uses (Rother et al. 2004; Stria et al. 2014, Sec. 2.2).
//!
//! Written here because no well-kept crate implements it: the graph crates on crates.io offer
//! Edmonds–Karp or push–relabel on general graphs, which are several times slower on the
//! short-path grid graphs of image segmentation, and none keeps BK's search trees.
//!
//! Two search trees grow from the terminals; when they touch, the path is augmented and the
//! orphaned nodes are re-adopted or freed. Terminal edges are stored as one signed residual per
//! node (positive: from the source; negative: to the sink). Arcs are added in sister pairs
//! (index `a ^ 1` is the reverse arc). The graph can be [reset](Graph::reset) and re-weighted
//! to solve a new cut over the same topology (GrabCut's iterations change only terminal weights).
//!
//! Cost: worst case O(V·E²·|C|) for a minimum cut of value |C|; in practice close to linear on
//! image grids (the paper's motivation for it).

use std::collections::VecDeque;

const NONE: u32 = u32::MAX;
const TERMINAL: u32 = u32::MAX - 1;
const ORPHAN: u32 = u32::MAX - 2;
const INFINITE_DISTANCE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Node {
    first_arc: u32,
    /// Arc to the parent in its tree, or TERMINAL, ORPHAN, NONE (free).
    parent: u32,
    in_sink_tree: bool,
    in_active_queue: bool,
    /// Residual terminal capacity: > 0 from the source, < 0 to the sink.
    terminal_residual: f64,
    timestamp: u32,
    distance: u32,
}

#[derive(Debug, Clone)]
struct Arc {
    head: u32,
    next: u32,
    residual: f64,
}

/// A flow network over `n` non-terminal nodes plus the source and the sink.
#[derive(Debug, Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    arcs: Vec<Arc>,
    capacities: Vec<f64>,
    flow: f64,
    active: VecDeque<u32>,
    orphans: VecDeque<u32>,
    time: u32,
}

impl Graph {
    /// A graph of `node_count` nodes and no arcs; `arc_pairs` is a capacity hint.
    pub fn new(node_count: usize, arc_pairs: usize) -> Self {
        let node = Node {
            first_arc: NONE,
            parent: NONE,
            in_sink_tree: false,
            in_active_queue: false,
            terminal_residual: 0.0,
            timestamp: 0,
            distance: 0,
        };
        Self {
            nodes: vec![node; node_count],
            arcs: Vec::with_capacity(2 * arc_pairs),
            capacities: Vec::with_capacity(2 * arc_pairs),
            flow: 0.0,
            active: VecDeque::new(),
            orphans: VecDeque::new(),
            time: 0,
        }
    }

    /// Adds the arc `from → to` with capacity `capacity` and `to → from` with `reverse_capacity`.
    pub fn add_edge(&mut self, from: usize, to: usize, capacity: f64, reverse_capacity: f64) {
        assert!(from != to, "no self-loops");
        assert!(capacity >= 0.0 && reverse_capacity >= 0.0);
        let a = self.arcs.len() as u32;
        self.arcs.push(Arc {
            head: to as u32,
            next: self.nodes[from].first_arc,
            residual: capacity,
        });
        self.nodes[from].first_arc = a;
        self.arcs.push(Arc {
            head: from as u32,
            next: self.nodes[to].first_arc,
            residual: reverse_capacity,
        });
        self.nodes[to].first_arc = a + 1;
        self.capacities.push(capacity);
        self.capacities.push(reverse_capacity);
    }

    /// Adds terminal capacities: `source` on source → node, `sink` on node → sink. Both may be
    /// any finite values; only their difference matters to the cut, the common part is
    /// counted as flow.
    pub fn add_terminal_weights(&mut self, node: usize, source: f64, sink: f64) {
        let n = &mut self.nodes[node];
        let (mut source, mut sink) = (source, sink);
        if n.terminal_residual > 0.0 {
            source += n.terminal_residual;
        } else {
            sink -= n.terminal_residual;
        }
        self.flow += source.min(sink);
        n.terminal_residual = source - sink;
    }

    /// Restores every arc's capacity and clears terminal weights and flow, keeping the topology.
    pub fn reset(&mut self) {
        for (arc, &c) in self.arcs.iter_mut().zip(&self.capacities) {
            arc.residual = c;
        }
        for n in &mut self.nodes {
            n.parent = NONE;
            n.in_sink_tree = false;
            n.in_active_queue = false;
            n.terminal_residual = 0.0;
            n.timestamp = 0;
            n.distance = 0;
        }
        self.flow = 0.0;
        self.active.clear();
        self.orphans.clear();
        self.time = 0;
    }

    /// Computes the maximum flow, which equals the minimum cut's capacity.
    pub fn max_flow(&mut self) -> f64 {
        self.init_trees();
        let mut current: u32 = NONE;
        loop {
            let i = if current != NONE && self.nodes[current as usize].parent != NONE {
                current
            } else {
                match self.next_active() {
                    Some(i) => i,
                    None => break,
                }
            };
            let middle = self.grow(i);
            self.time += 1;
            if middle == NONE {
                current = NONE;
            } else {
                current = i;
                self.augment(middle);
                while let Some(o) = self.orphans.pop_front() {
                    let sink_tree = self.nodes[o as usize].in_sink_tree;
                    self.adopt_orphan(o, sink_tree);
                }
            }
        }
        self.flow
    }

    /// After [`max_flow`](Self::max_flow): whether `node` is on the source side of a minimum cut.
    /// Free nodes, which may go either way, are put on the source side.
    pub fn is_source_side(&self, node: usize) -> bool {
        let n = &self.nodes[node];
        n.parent == NONE || !n.in_sink_tree
    }

    fn init_trees(&mut self) {
        self.active.clear();
        self.orphans.clear();
        self.time = 0;
        for i in 0..self.nodes.len() {
            let n = &mut self.nodes[i];
            n.in_active_queue = false;
            n.timestamp = 0;
            if n.terminal_residual > 0.0 {
                n.in_sink_tree = false;
                n.parent = TERMINAL;
                n.distance = 1;
            } else if n.terminal_residual < 0.0 {
                n.in_sink_tree = true;
                n.parent = TERMINAL;
                n.distance = 1;
            } else {
                n.parent = NONE;
                continue;
            }
            self.set_active(i as u32);
        }
    }

    fn set_active(&mut self, i: u32) {
        let n = &mut self.nodes[i as usize];
        if !n.in_active_queue {
            n.in_active_queue = true;
            self.active.push_back(i);
        }
    }

    fn next_active(&mut self) -> Option<u32> {
        while let Some(i) = self.active.pop_front() {
            let n = &mut self.nodes[i as usize];
            n.in_active_queue = false;
            if n.parent != NONE {
                return Some(i);
            }
        }
        None
    }

    fn sister(a: u32) -> u32 {
        a ^ 1
    }

    /// Grows the tree of active node `i`; returns the arc (source-tree tail to sink-tree head)
    /// where the trees touch, or NONE.
    fn grow(&mut self, i: u32) -> u32 {
        let (i_sink, i_time, i_dist) = {
            let n = &self.nodes[i as usize];
            (n.in_sink_tree, n.timestamp, n.distance)
        };
        let mut a = self.nodes[i as usize].first_arc;
        while a != NONE {
            let arc_residual = if i_sink {
                self.arcs[Self::sister(a) as usize].residual
            } else {
                self.arcs[a as usize].residual
            };
            let next = self.arcs[a as usize].next;
            if arc_residual > 0.0 {
                let j = self.arcs[a as usize].head;
                let jn = &mut self.nodes[j as usize];
                if jn.parent == NONE {
                    jn.in_sink_tree = i_sink;
                    jn.parent = Self::sister(a);
                    jn.timestamp = i_time;
                    jn.distance = i_dist + 1;
                    self.set_active(j);
                } else if jn.in_sink_tree != i_sink {
                    return if i_sink { Self::sister(a) } else { a };
                } else if jn.timestamp <= i_time && jn.distance > i_dist {
                    // Heuristic of BK: make the path to the terminal shorter.
                    jn.parent = Self::sister(a);
                    jn.timestamp = i_time;
                    jn.distance = i_dist + 1;
                }
            }
            a = next;
        }
        NONE
    }

    fn set_orphan(&mut self, i: u32) {
        self.nodes[i as usize].parent = ORPHAN;
        self.orphans.push_front(i);
    }

    fn augment(&mut self, middle: u32) {
        // Bottleneck along source tree, middle arc, sink tree.
        let mut bottleneck = self.arcs[middle as usize].residual;
        let mut i = self.arcs[Self::sister(middle) as usize].head;
        loop {
            let a = self.nodes[i as usize].parent;
            if a == TERMINAL {
                break;
            }
            bottleneck = bottleneck.min(self.arcs[Self::sister(a) as usize].residual);
            i = self.arcs[a as usize].head;
        }
        bottleneck = bottleneck.min(self.nodes[i as usize].terminal_residual);
        let mut i = self.arcs[middle as usize].head;
        loop {
            let a = self.nodes[i as usize].parent;
            if a == TERMINAL {
                break;
            }
            bottleneck = bottleneck.min(self.arcs[a as usize].residual);
            i = self.arcs[a as usize].head;
        }
        bottleneck = bottleneck.min(-self.nodes[i as usize].terminal_residual);

        self.arcs[Self::sister(middle) as usize].residual += bottleneck;
        self.arcs[middle as usize].residual -= bottleneck;
        let mut i = self.arcs[Self::sister(middle) as usize].head;
        loop {
            let a = self.nodes[i as usize].parent;
            if a == TERMINAL {
                break;
            }
            self.arcs[a as usize].residual += bottleneck;
            let s = Self::sister(a) as usize;
            self.arcs[s].residual -= bottleneck;
            if self.arcs[s].residual <= 0.0 {
                self.arcs[s].residual = 0.0;
                self.set_orphan(i);
            }
            i = self.arcs[a as usize].head;
        }
        self.nodes[i as usize].terminal_residual -= bottleneck;
        if self.nodes[i as usize].terminal_residual <= 0.0 {
            self.nodes[i as usize].terminal_residual = 0.0;
            self.set_orphan(i);
        }
        let mut i = self.arcs[middle as usize].head;
        loop {
            let a = self.nodes[i as usize].parent;
            if a == TERMINAL {
                break;
            }
            self.arcs[Self::sister(a) as usize].residual += bottleneck;
            self.arcs[a as usize].residual -= bottleneck;
            if self.arcs[a as usize].residual <= 0.0 {
                self.arcs[a as usize].residual = 0.0;
                self.set_orphan(i);
            }
            i = self.arcs[a as usize].head;
        }
        self.nodes[i as usize].terminal_residual += bottleneck;
        if self.nodes[i as usize].terminal_residual >= 0.0 {
            self.nodes[i as usize].terminal_residual = 0.0;
            self.set_orphan(i);
        }
        self.flow += bottleneck;
    }

    /// The distance of `j` to its tree's terminal, or INFINITE_DISTANCE if its path reaches an
    /// orphan; marks the nodes on a valid path with the current time.
    fn distance_to_terminal(&mut self, start: u32) -> u32 {
        let mut j = start;
        let mut d: u32 = 0;
        loop {
            let n = &self.nodes[j as usize];
            if n.timestamp == self.time {
                d += n.distance;
                break;
            }
            let a = n.parent;
            d += 1;
            if a == TERMINAL {
                let n = &mut self.nodes[j as usize];
                n.timestamp = self.time;
                n.distance = 1;
                break;
            }
            if a == ORPHAN {
                return INFINITE_DISTANCE;
            }
            j = self.arcs[a as usize].head;
        }
        // Mark the path with distances.
        let mut j = start;
        let mut dist = d;
        while self.nodes[j as usize].timestamp != self.time {
            let n = &mut self.nodes[j as usize];
            n.timestamp = self.time;
            n.distance = dist;
            dist -= 1;
            j = self.arcs[n.parent as usize].head;
        }
        d
    }

    /// Looks for a new parent of orphan `i` in its own tree; frees it if there is none.
    fn adopt_orphan(&mut self, i: u32, sink_tree: bool) {
        let mut best_arc = NONE;
        let mut best_distance = INFINITE_DISTANCE;
        let mut a0 = self.nodes[i as usize].first_arc;
        while a0 != NONE {
            // A source-tree parent j must be able to send to i (j → i is the sister of a0);
            // a sink-tree parent must be able to receive from i (a0 itself).
            let residual = if sink_tree {
                self.arcs[a0 as usize].residual
            } else {
                self.arcs[Self::sister(a0) as usize].residual
            };
            if residual > 0.0 {
                let j = self.arcs[a0 as usize].head;
                let jn = &self.nodes[j as usize];
                if jn.in_sink_tree == sink_tree && jn.parent != NONE {
                    let d = self.distance_to_terminal(j);
                    if d < best_distance {
                        best_distance = d;
                        best_arc = a0;
                    }
                }
            }
            a0 = self.arcs[a0 as usize].next;
        }
        if best_arc != NONE {
            let n = &mut self.nodes[i as usize];
            n.parent = best_arc;
            n.timestamp = self.time;
            n.distance = best_distance + 1;
            return;
        }
        self.nodes[i as usize].parent = NONE;
        let mut a0 = self.nodes[i as usize].first_arc;
        while a0 != NONE {
            let j = self.arcs[a0 as usize].head;
            let (j_sink, j_parent) = {
                let jn = &self.nodes[j as usize];
                (jn.in_sink_tree, jn.parent)
            };
            if j_sink == sink_tree && j_parent != NONE {
                let residual = if sink_tree {
                    self.arcs[a0 as usize].residual
                } else {
                    self.arcs[Self::sister(a0) as usize].residual
                };
                if residual > 0.0 {
                    self.set_active(j);
                }
                if j_parent != TERMINAL
                    && j_parent != ORPHAN
                    && self.arcs[j_parent as usize].head == i
                {
                    self.set_orphan_rear(j);
                }
            }
            a0 = self.arcs[a0 as usize].next;
        }
    }

    fn set_orphan_rear(&mut self, i: u32) {
        self.nodes[i as usize].parent = ORPHAN;
        self.orphans.push_back(i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A network in plain form, for the reference solvers.
    struct Network {
        n: usize,
        source: Vec<f64>,
        sink: Vec<f64>,
        edges: Vec<(usize, usize, f64, f64)>,
    }

    impl Network {
        fn random(rng: &mut ChaCha8Rng, n: usize, edge_probability: f64) -> Self {
            let mut edges = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    if rng.random_bool(edge_probability) {
                        let c = |rng: &mut ChaCha8Rng| {
                            if rng.random_bool(0.2) {
                                0.0
                            } else {
                                f64::from(rng.random_range(1..10u8))
                            }
                        };
                        edges.push((i, j, c(rng), c(rng)));
                    }
                }
            }
            let t = |rng: &mut ChaCha8Rng| {
                if rng.random_bool(0.4) {
                    0.0
                } else {
                    f64::from(rng.random_range(1..20u8))
                }
            };
            Self {
                n,
                source: (0..n).map(|_| t(rng)).collect(),
                sink: (0..n).map(|_| t(rng)).collect(),
                edges,
            }
        }

        fn grid(rng: &mut ChaCha8Rng, w: usize, h: usize) -> Self {
            let mut edges = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    let i = y * w + x;
                    for (dx, dy) in [(1, 0), (0, 1), (1, 1)] {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx < w && ny < h {
                            let c = f64::from(rng.random_range(0..8u8));
                            edges.push((i, ny * w + nx, c, c));
                        }
                    }
                }
            }
            let n = w * h;
            Self {
                n,
                source: (0..n)
                    .map(|_| f64::from(rng.random_range(0..12u8)))
                    .collect(),
                sink: (0..n)
                    .map(|_| f64::from(rng.random_range(0..12u8)))
                    .collect(),
                edges,
            }
        }

        fn solve_bk(&self) -> (f64, Vec<bool>) {
            let mut g = Graph::new(self.n, self.edges.len());
            for &(i, j, c, r) in &self.edges {
                g.add_edge(i, j, c, r);
            }
            for i in 0..self.n {
                g.add_terminal_weights(i, self.source[i], self.sink[i]);
            }
            let flow = g.max_flow();
            (flow, (0..self.n).map(|i| g.is_source_side(i)).collect())
        }

        fn cut_cost(&self, source_side: &[bool]) -> f64 {
            let mut cost = 0.0;
            for i in 0..self.n {
                cost += if source_side[i] {
                    self.sink[i]
                } else {
                    self.source[i]
                };
            }
            for &(i, j, c, r) in &self.edges {
                if source_side[i] && !source_side[j] {
                    cost += c;
                }
                if source_side[j] && !source_side[i] {
                    cost += r;
                }
            }
            cost
        }

        fn brute_force_min_cut(&self) -> f64 {
            (0..1u32 << self.n)
                .map(|bits| {
                    let side: Vec<bool> = (0..self.n).map(|i| bits >> i & 1 == 1).collect();
                    self.cut_cost(&side)
                })
                .fold(f64::INFINITY, f64::min)
        }

        /// Edmonds–Karp on an adjacency matrix with source n and sink n + 1.
        fn edmonds_karp(&self) -> f64 {
            let size = self.n + 2;
            let (s, t) = (self.n, self.n + 1);
            let mut cap = vec![vec![0.0f64; size]; size];
            for i in 0..self.n {
                cap[s][i] += self.source[i];
                cap[i][t] += self.sink[i];
            }
            for &(i, j, c, r) in &self.edges {
                cap[i][j] += c;
                cap[j][i] += r;
            }
            let mut flow = 0.0;
            loop {
                let mut parent = vec![usize::MAX; size];
                parent[s] = s;
                let mut queue = VecDeque::from([s]);
                while let Some(u) = queue.pop_front() {
                    for v in 0..size {
                        if parent[v] == usize::MAX && cap[u][v] > 0.0 {
                            parent[v] = u;
                            queue.push_back(v);
                        }
                    }
                }
                if parent[t] == usize::MAX {
                    return flow;
                }
                let mut b = f64::INFINITY;
                let mut v = t;
                while v != s {
                    b = b.min(cap[parent[v]][v]);
                    v = parent[v];
                }
                let mut v = t;
                while v != s {
                    cap[parent[v]][v] -= b;
                    cap[v][parent[v]] += b;
                    v = parent[v];
                }
                flow += b;
            }
        }
    }

    #[test]
    fn equals_brute_force_min_cut_on_random_small_graphs() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for trial in 0..400 {
            let n = rng.random_range(1..=10);
            let net = Network::random(&mut rng, n, 0.5);
            let (flow, side) = net.solve_bk();
            let best = net.brute_force_min_cut();
            assert!(
                (flow - best).abs() < 1e-9,
                "trial {trial}: flow {flow} vs min cut {best}"
            );
            assert!(
                (net.cut_cost(&side) - best).abs() < 1e-9,
                "trial {trial}: the labelling is not a minimum cut"
            );
        }
    }

    #[test]
    fn equals_edmonds_karp_on_random_grids() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..12 {
            let (w, h) = (rng.random_range(5..20), rng.random_range(5..20));
            let net = Network::grid(&mut rng, w, h);
            let (flow, side) = net.solve_bk();
            let reference = net.edmonds_karp();
            assert!((flow - reference).abs() < 1e-6, "{flow} vs {reference}");
            assert!((net.cut_cost(&side) - reference).abs() < 1e-6);
        }
    }

    #[test]
    fn reset_solves_a_new_cut_on_the_same_topology() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let first = Network::grid(&mut rng, 9, 7);
        let mut second = Network::grid(&mut rng, 9, 7);
        second.edges = first.edges.clone();
        let mut g = Graph::new(first.n, first.edges.len());
        for &(i, j, c, r) in &first.edges {
            g.add_edge(i, j, c, r);
        }
        for net in [&first, &second] {
            g.reset();
            for i in 0..net.n {
                g.add_terminal_weights(i, net.source[i], net.sink[i]);
            }
            assert!((g.max_flow() - net.edmonds_karp()).abs() < 1e-9);
        }
    }
}
