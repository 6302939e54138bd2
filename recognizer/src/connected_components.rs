//! Connected components of a binary mask: the garment is the largest 8-connected foreground
//! component, and its holes (background not 4-connected to the image border) are filled
//! (Stria et al. 2014, Sec. 2.2–2.3: one garment, one outer contour).
//!
//! Foreground is 8-connected and background 4-connected, the dual pair for which every
//! 8-component has a well-defined outer boundary (the one Moore tracing follows).
//!
//! Cost: O(W·H) for each pass (breadth-first flood fills).

/// The 8-connected components of a mask.
#[derive(Debug, Clone)]
pub struct Components {
    /// Component index + 1 of each pixel, 0 for background.
    labels: Vec<u32>,
    /// Pixel count of each component.
    sizes: Vec<usize>,
}

impl Components {
    /// Labels the 8-connected foreground components of a `width`×`height` mask.
    pub fn label(mask: &[bool], width: usize, height: usize) -> Self {
        assert_eq!(mask.len(), width * height);
        let mut labels = vec![0u32; mask.len()];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for start in 0..mask.len() {
            if !mask[start] || labels[start] != 0 {
                continue;
            }
            let id = sizes.len() as u32 + 1;
            labels[start] = id;
            stack.push(start);
            let mut size = 0;
            while let Some(p) = stack.pop() {
                size += 1;
                let (x, y) = (p % width, p / width);
                for ny in y.saturating_sub(1)..=(y + 1).min(height - 1) {
                    for nx in x.saturating_sub(1)..=(x + 1).min(width - 1) {
                        let q = ny * width + nx;
                        if mask[q] && labels[q] == 0 {
                            labels[q] = id;
                            stack.push(q);
                        }
                    }
                }
            }
            sizes.push(size);
        }
        Self { labels, sizes }
    }

    /// Pixel counts of the components, largest first.
    pub fn sizes_descending(&self) -> Vec<usize> {
        let mut s = self.sizes.clone();
        s.sort_unstable_by(|a, b| b.cmp(a));
        s
    }

    /// The mask of the largest component (the first in raster order among equals), or `None`
    /// if there is no foreground.
    pub fn largest(&self) -> Option<Vec<bool>> {
        let (index, _) = self
            .sizes
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
        let id = index as u32 + 1;
        Some(self.labels.iter().map(|&l| l == id).collect())
    }
}

/// Sets every background pixel that is not 4-connected to the image border.
pub fn fill_holes(mask: &mut [bool], width: usize, height: usize) {
    assert_eq!(mask.len(), width * height);
    let mut outside = vec![false; mask.len()];
    let mut stack: Vec<usize> = (0..width)
        .flat_map(|x| [x, (height - 1) * width + x])
        .chain((0..height).flat_map(|y| [y * width, y * width + width - 1]))
        .filter(|&p| !mask[p])
        .collect();
    for &p in &stack {
        outside[p] = true;
    }
    while let Some(p) = stack.pop() {
        let (x, y) = (p % width, p / width);
        let mut visit = |q: usize| {
            if !mask[q] && !outside[q] {
                outside[q] = true;
                stack.push(q);
            }
        };
        if x > 0 {
            visit(p - 1);
        }
        if x + 1 < width {
            visit(p + 1);
        }
        if y > 0 {
            visit(p - width);
        }
        if y + 1 < height {
            visit(p + width);
        }
    }
    for (m, o) in mask.iter_mut().zip(outside) {
        *m = !o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        let w = rows[0].len();
        (rows.iter().flat_map(|r| r.chars().map(|c| c == '#')).collect(), w, rows.len())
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
