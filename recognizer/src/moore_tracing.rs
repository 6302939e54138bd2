//! Moore neighbour tracing of the outer boundary of an 8-connected region (Gonzalez, Woods and
//! Eddins, "Digital Image Processing Using MATLAB", 2009; Stria et al. 2014, Sec. 2.3), with
//! Jacob's stopping criterion: stop at the start pixel when the next step would repeat the first.
//!
//! The trace starts at the region's first pixel in raster order (topmost, then leftmost), whose
//! west neighbour is background, and scans each pixel's 8 neighbours clockwise in image
//! coordinates (y down) from the background pixel it came from. So the contour is **clockwise
//! on the screen** (positive shoelace area in image coordinates). It visits exactly the region's
//! pixels that are 4-adjacent to the outer background; a pixel is listed again each time the
//! trace passes it (1-pixel spurs and one-pixel bridges are walked out and back). Pixels outside
//! the image count as background, so regions touching the border are traced correctly.
//!
//! Cost: O(L) for a contour of L steps, plus O(W·H) to find the start pixel.

/// The 8 neighbours clockwise on the screen, starting west.
const CLOCKWISE: [(i64, i64); 8] = [
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
];

fn direction_index(dx: i64, dy: i64) -> usize {
    CLOCKWISE
        .iter()
        .position(|&d| d == (dx, dy))
        .expect("a unit step")
}

/// The outer contour of the region containing the first foreground pixel in raster order, as
/// pixel indices `[x, y]`; `None` if the mask is empty.
pub fn trace_outer_contour(mask: &[bool], width: usize, height: usize) -> Option<Vec<[u32; 2]>> {
    assert_eq!(mask.len(), width * height);
    let first = mask.iter().position(|&m| m)?;
    let start = ((first % width) as i64, (first / width) as i64);
    let is_foreground = |(x, y): (i64, i64)| {
        x >= 0
            && y >= 0
            && (x as usize) < width
            && (y as usize) < height
            && mask[y as usize * width + x as usize]
    };
    // One step from pixel p entered with background neighbour in direction `back`.
    let step = |p: (i64, i64), back: usize| -> Option<((i64, i64), usize)> {
        (1..8).find_map(|k| {
            let d = CLOCKWISE[(back + k) % 8];
            let q = (p.0 + d.0, p.1 + d.1);
            is_foreground(q).then(|| {
                let prev = CLOCKWISE[(back + k - 1) % 8];
                let b = (p.0 + prev.0, p.1 + prev.1);
                (q, direction_index(b.0 - q.0, b.1 - q.1))
            })
        })
    };
    let as_pixel = |p: (i64, i64)| [p.0 as u32, p.1 as u32];
    let mut contour = vec![as_pixel(start)];
    let Some((second, mut back)) = step(start, 0) else {
        return Some(contour);
    };
    let mut p = second;
    contour.push(as_pixel(p));
    loop {
        let (q, next_back) = step(p, back).expect("a pixel reached from a neighbour has one");
        if p == start && q == second {
            contour.pop();
            return Some(contour);
        }
        p = q;
        back = next_back;
        contour.push(as_pixel(p));
    }
}

/// Twice the signed area (shoelace) of a closed pixel polygon: positive when clockwise on the
/// screen (image coordinates, y down).
pub fn doubled_signed_area(contour: &[[u32; 2]]) -> i64 {
    let n = contour.len();
    (0..n)
        .map(|i| {
            let (a, b) = (contour[i], contour[(i + 1) % n]);
            i64::from(a[0]) * i64::from(b[1]) - i64::from(b[0]) * i64::from(a[1])
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::connected_components::Components;
    use crate::test_scene::{flood_labels, parse_mask as parse};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeSet;

    /// The independent truth: region pixels 4-adjacent to the background component that
    /// touches the outside (4-connected, through a one-pixel frame around the image).
    fn outer_boundary(mask: &[bool], w: usize, h: usize) -> BTreeSet<[u32; 2]> {
        let (pw, ph) = (w + 2, h + 2);
        let padded: Vec<bool> = (0..pw * ph)
            .map(|i| {
                let (x, y) = (i % pw, i / pw);
                x >= 1 && y >= 1 && x <= w && y <= h && mask[(y - 1) * w + x - 1]
            })
            .collect();
        let background = flood_labels(&padded, pw, ph, false, false);
        let outside = |x: usize, y: usize| background[y * pw + x] == background[0];
        let mut set = BTreeSet::new();
        for y in 1..=h {
            for x in 1..=w {
                if padded[y * pw + x]
                    && (outside(x - 1, y)
                        || outside(x + 1, y)
                        || outside(x, y - 1)
                        || outside(x, y + 1))
                {
                    set.insert([(x - 1) as u32, (y - 1) as u32]);
                }
            }
        }
        set
    }

    fn check(mask: &[bool], w: usize, h: usize) -> Vec<[u32; 2]> {
        let contour = trace_outer_contour(mask, w, h).unwrap();
        let visited: BTreeSet<[u32; 2]> = contour.iter().copied().collect();
        assert_eq!(visited, outer_boundary(mask, w, h));
        let n = contour.len();
        for i in 0..n {
            let (a, b) = (contour[i], contour[(i + 1) % n]);
            let (dx, dy) = (a[0].abs_diff(b[0]), a[1].abs_diff(b[1]));
            assert!(
                n == 1 || (dx <= 1 && dy <= 1 && dx + dy > 0),
                "{a:?} → {b:?} is not an 8-step"
            );
        }
        assert!(
            doubled_signed_area(&contour) >= 0,
            "not clockwise on the screen"
        );
        contour
    }

    #[test]
    fn single_pixel_and_pair() {
        let (m, w, h) = parse(&["...", ".#.", "..."]);
        assert_eq!(check(&m, w, h), vec![[1, 1]]);
        let (m, w, h) = parse(&["##"]);
        assert_eq!(check(&m, w, h), vec![[0, 0], [1, 0]]);
    }

    #[test]
    fn square_is_traced_clockwise_from_the_top_left() {
        let (m, w, h) = parse(&["....", ".##.", ".##.", "...."]);
        assert_eq!(check(&m, w, h), vec![[1, 1], [2, 1], [2, 2], [1, 2]]);
    }

    #[test]
    fn one_pixel_spur_is_walked_out_and_back() {
        let (m, w, h) = parse(&["..#..", "..#..", "#####", "#####"]);
        let c = check(&m, w, h);
        // The spur's tip comes first, its middle pixel is passed twice.
        assert_eq!(c[0], [2, 0]);
        assert_eq!(c.iter().filter(|p| **p == [2, 1]).count(), 2);
        assert_eq!(c.len(), 12);
    }

    #[test]
    fn shapes_touching_the_border_and_diagonal_bridges() {
        let (m, w, h) = parse(&["###", "#.#", "###"]);
        assert_eq!(check(&m, w, h).len(), 8);
        let (m, w, h) = parse(&["#...", ".#..", "..##", "..##"]);
        let c = check(&m, w, h);
        assert_eq!(
            c.iter().filter(|p| **p == [1, 1]).count(),
            2,
            "bridge pixel passed twice"
        );
    }

    #[test]
    fn equals_the_outer_boundary_on_random_shapes() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for _ in 0..300 {
            let (w, h) = (rng.random_range(1..24), rng.random_range(1..24));
            let p = rng.random_range(0.3..0.8);
            let noise: Vec<bool> = (0..w * h).map(|_| rng.random_bool(p)).collect();
            let Some(region) = Components::label(&noise, w, h).largest() else {
                continue;
            };
            // One 8-connected region per mask, holes and spurs included.
            check(&region, w, h);
        }
    }
}
