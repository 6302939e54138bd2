//! Connected components of a binary mask: the garment is the largest 8-connected foreground
//! component, and its holes (background not 4-connected to the image border) are filled
//! (Stria et al. 2014, Sec. 2.2–2.3: one garment, one outer contour).
//!
//! Foreground is 8-connected and background 4-connected, the dual pair for which every
//! 8-component has a well-defined outer boundary (the one Moore tracing follows).
//!
//! Both work on runs (row-wise run-length encoding) joined by union–find, so the cost is
//! O(W·H) to find the runs and near O(R) in the number R of runs after that, which for a
//! garment mask is a few per row.

/// A maximal horizontal run of equal pixels `[x0, x1)` in row `y`.
#[derive(Debug, Clone, Copy)]
struct Run {
    y: usize,
    x0: usize,
    x1: usize,
}

/// The runs of pixels equal to `value`, row by row, with the index of each row's first run.
fn runs(mask: &[bool], width: usize, height: usize, value: bool) -> (Vec<Run>, Vec<usize>) {
    let mut runs = Vec::new();
    let mut row_start = Vec::with_capacity(height + 1);
    for y in 0..height {
        row_start.push(runs.len());
        let row = &mask[y * width..(y + 1) * width];
        let mut x = 0;
        while x < width {
            if row[x] == value {
                let x0 = x;
                while x < width && row[x] == value {
                    x += 1;
                }
                runs.push(Run { y, x0, x1: x });
            } else {
                x += 1;
            }
        }
    }
    row_start.push(runs.len());
    (runs, row_start)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index is the root, so roots follow raster order.
        parent[ra.max(rb)] = ra.min(rb);
    }
}

/// Joins runs of consecutive rows that touch: with `diagonal`, runs one pixel apart diagonally
/// touch too (8-connectivity), else they must share a column (4-connectivity).
fn join_runs(runs: &[Run], row_start: &[usize], diagonal: bool) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..runs.len()).collect();
    let reach = usize::from(diagonal);
    for y in 1..row_start.len() - 1 {
        let (above, here) = (
            row_start[y - 1]..row_start[y],
            row_start[y]..row_start[y + 1],
        );
        let mut a = above.start;
        for b in here {
            let r = runs[b];
            // Skip runs above that end before this one can touch.
            while a < above.end && runs[a].x1 + reach <= r.x0 {
                a += 1;
            }
            let mut k = a;
            while k < above.end && runs[k].x0 < r.x1 + reach {
                union(&mut parent, k, b);
                k += 1;
            }
        }
    }
    (0..runs.len()).map(|i| find(&mut parent, i)).collect()
}

/// The 8-connected components of a mask.
#[derive(Debug, Clone)]
pub struct Components {
    runs: Vec<Run>,
    /// Root run of each run.
    roots: Vec<usize>,
    width: usize,
    height: usize,
}

impl Components {
    /// Labels the 8-connected foreground components of a `width`×`height` mask.
    pub fn label(mask: &[bool], width: usize, height: usize) -> Self {
        assert_eq!(mask.len(), width * height);
        let (runs, row_start) = runs(mask, width, height, true);
        let roots = join_runs(&runs, &row_start, true);
        Self {
            runs,
            roots,
            width,
            height,
        }
    }

    /// Pixel count of every component, indexed by root run.
    fn sizes(&self) -> Vec<usize> {
        let mut sizes = vec![0; self.runs.len()];
        for (run, &root) in self.runs.iter().zip(&self.roots) {
            sizes[root] += run.x1 - run.x0;
        }
        sizes
    }

    /// Pixel counts of the components, largest first.
    pub fn sizes_descending(&self) -> Vec<usize> {
        let mut s: Vec<usize> = self.sizes().into_iter().filter(|&n| n > 0).collect();
        s.sort_unstable_by(|a, b| b.cmp(a));
        s
    }

    /// The mask of every component of at least `min_pixels` pixels.
    pub fn at_least(&self, min_pixels: usize) -> Vec<bool> {
        let sizes = self.sizes();
        let mut mask = vec![false; self.width * self.height];
        for (run, &r) in self.runs.iter().zip(&self.roots) {
            if sizes[r] >= min_pixels {
                mask[run.y * self.width + run.x0..run.y * self.width + run.x1].fill(true);
            }
        }
        mask
    }

    /// The mask of the largest component (the first in raster order among equals), or `None`
    /// if there is no foreground.
    pub fn largest(&self) -> Option<Vec<bool>> {
        let sizes = self.sizes();
        let (root, _) = sizes
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
        let mut mask = vec![false; self.width * self.height];
        for (run, &r) in self.runs.iter().zip(&self.roots) {
            if r == root {
                mask[run.y * self.width + run.x0..run.y * self.width + run.x1].fill(true);
            }
        }
        Some(mask)
    }
}

/// Sets every background pixel that is not 4-connected to the image border.
pub fn fill_holes(mask: &mut [bool], width: usize, height: usize) {
    assert_eq!(mask.len(), width * height);
    let (runs, row_start) = runs(mask, width, height, false);
    let roots = join_runs(&runs, &row_start, false);
    let mut outside = vec![false; runs.len()];
    for (run, &root) in runs.iter().zip(&roots) {
        if run.y == 0 || run.y + 1 == height || run.x0 == 0 || run.x1 == width {
            outside[root] = true;
        }
    }
    for (run, &root) in runs.iter().zip(&roots) {
        if !outside[root] {
            mask[run.y * width + run.x0..run.y * width + run.x1].fill(true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scene::{flood_labels, parse_mask as parse};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn equals_flood_fill_on_random_masks() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        for _ in 0..300 {
            let (w, h) = (rng.random_range(1..20), rng.random_range(1..20));
            let p = rng.random_range(0.2..0.8);
            let mask: Vec<bool> = (0..w * h).map(|_| rng.random_bool(p)).collect();
            let oracle = flood_labels(&mask, w, h, true, true);
            let mut sizes = std::collections::HashMap::new();
            for &l in oracle.iter().filter(|l| **l != usize::MAX) {
                *sizes.entry(l).or_insert(0usize) += 1;
            }
            let mut expected: Vec<usize> = sizes.values().copied().collect();
            expected.sort_unstable_by(|a, b| b.cmp(a));
            let c = Components::label(&mask, w, h);
            assert_eq!(c.sizes_descending(), expected);
            // `at_least`: the pixels whose flood-filled component has at least `min` pixels.
            let min = rng.random_range(1..8);
            let big: Vec<bool> = oracle
                .iter()
                .map(|l| *l != usize::MAX && sizes[l] >= min)
                .collect();
            assert_eq!(c.at_least(min), big);
            // Holes: background pixels whose 4-component does not reach the border.
            let background = flood_labels(&mask, w, h, false, false);
            let mut open = std::collections::HashSet::new();
            for (i, &l) in background.iter().enumerate() {
                let (x, y) = (i % w, i / w);
                if l != usize::MAX && (x == 0 || y == 0 || x + 1 == w || y + 1 == h) {
                    open.insert(l);
                }
            }
            let mut filled = mask.clone();
            fill_holes(&mut filled, w, h);
            for i in 0..mask.len() {
                let hole = background[i] != usize::MAX && !open.contains(&background[i]);
                assert_eq!(filled[i], mask[i] || hole);
            }
        }
    }

    #[test]
    fn diagonal_pixels_are_one_component_and_the_largest_wins() {
        let (mask, w, h) = parse(&["#....", ".#..#", "..#.#", "....#", "##..."]);
        let c = Components::label(&mask, w, h);
        assert_eq!(c.sizes_descending(), vec![3, 3, 2]);
        // Equal sizes: the first in raster order (the diagonal) is the largest.
        let largest = c.largest().unwrap();
        assert!(largest[0] && largest[w + 1] && largest[2 * w + 2] && !largest[w + 4]);
        assert!(Components::label(&[false; 4], 2, 2).largest().is_none());
    }

    #[test]
    fn holes_are_filled_but_diagonal_gaps_to_the_outside_are_not_holes() {
        let (mut mask, w, h) = parse(&[".....", ".###.", ".#.#.", ".###.", "....."]);
        fill_holes(&mut mask, w, h);
        assert!(mask[2 * w + 2]);
        // The centre touches the outside only diagonally: with 4-connected background it is a
        // hole of the 8-connected ring.
        let (mut mask, w, h) = parse(&[".#...", "#.#..", ".#...", "....."]);
        fill_holes(&mut mask, w, h);
        assert!(mask[w + 1]);
        let (mut mask, w, h) = parse(&["###", "#..", "###"]);
        fill_holes(&mut mask, w, h);
        assert!(!mask[w + 1], "open to the border");
    }
}
