//! Finding the table in a photo whose border is not table (beyond the paper: Stria et al. 2014
//! crop each photo to the table, Sec. 4, so the `auto` background's border strip is always
//! table). Photographed in a room, the strip sees the floor around the table, and the `auto`
//! cut takes the whole table, garment and all, for the garment.
//!
//! The sign of it is the shape of that first cut's region: it keeps off the image's border,
//! covers a large share of the image, and is nearly convex (a table seen from above, in
//! perspective too, is a convex polygon; a spread shirt or pair of pants is not). Such a region
//! is a table candidate: its convex hull, drawn in towards its centroid by a margin that keeps
//! the table's blurred edge out, is the region of interest ([`crate::region_of_interest`]) in
//! which [`crate::segmentation::segment_garment`] cuts again. The second cut stands only when it
//! finds a garment that keeps off the region's edge and covers a share of the region that a
//! garment on a table would; a spread towel, convex too, has no garment inside it, and its first
//! cut stands. Switch: [`crate::model::SegmentationParams::find_table_region`].
//!
//! The hull is Andrew's monotone chain (A. M. Andrew, "Another efficient algorithm for convex
//! hulls in two dimensions", 1979), written here because none of the recognizer's dependencies
//! has a 2D hull; on a mask only the two ends of each row's pixels can be hull points.
//!
//! Cost: O(W·H) to find each row's ends, O(H log H) for the hull of their ≤ 4·H corners.

/// The smallest share of the image a table candidate covers.
pub const MIN_TABLE_SHARE: f64 = 0.15;
/// The smallest ratio of a table candidate's area to its convex hull's.
pub const MIN_TABLE_SOLIDITY: f64 = 0.92;
/// The smallest share of the table region the garment found inside it covers (smaller, it is
/// more likely a print on a towel than a garment on a table).
pub const MIN_GARMENT_SHARE_OF_TABLE: f64 = 0.08;

/// A region of a mask that may be a table: its hull drawn in by a margin, and its area.
#[derive(Debug, Clone, PartialEq)]
pub struct TableCandidate {
    /// The hull drawn in, in pixels, its vertices in the order of a positive shoelace area.
    pub polygon: Vec<[f64; 2]>,
    /// The region's pixels.
    pub area_px: usize,
}

/// The table candidate of a full-resolution mask (row-major, `width`×`height`), its hull drawn
/// in by `margin_px`: `None` when the region touches the image's border, covers less than
/// [`MIN_TABLE_SHARE`] of the image, or is less convex than [`MIN_TABLE_SOLIDITY`].
pub fn table_candidate(
    mask: &[bool],
    width: usize,
    height: usize,
    margin_px: f64,
) -> Option<TableCandidate> {
    let mut corners = Vec::new();
    let mut area_px = 0;
    for (y, row) in mask.chunks_exact(width).enumerate() {
        let (Some(first), Some(last)) = (row.iter().position(|&m| m), row.iter().rposition(|&m| m))
        else {
            continue;
        };
        if y == 0 || y + 1 == height || first == 0 || last + 1 == width {
            return None;
        }
        area_px += row.iter().filter(|&&m| m).count();
        let (x0, x1, y0, y1) = (first as f64, (last + 1) as f64, y as f64, (y + 1) as f64);
        corners.extend([[x0, y0], [x0, y1], [x1, y0], [x1, y1]]);
    }
    if (area_px as f64) < MIN_TABLE_SHARE * (width * height) as f64 {
        return None;
    }
    let hull = convex_hull(corners);
    let hull_area = polygon_area(&hull);
    if (area_px as f64) < MIN_TABLE_SOLIDITY * hull_area {
        return None;
    }
    Some(TableCandidate {
        polygon: drawn_in(&hull, margin_px)?,
        area_px,
    })
}

/// The convex hull of `points`, counter-clockwise (positive area in a y-up frame, clockwise on
/// screen), without collinear vertices.
fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    // The lower chain left to right, then the upper chain back, each point popping the ones
    // it leaves inside; the upper chain rests on the lower chain's last point.
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() + 1);
    let push = |hull: &mut Vec<[f64; 2]>, floor: usize, p: [f64; 2]| {
        while hull.len() >= floor + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
        {
            hull.pop();
        }
        hull.push(p);
    };
    for &p in &points {
        push(&mut hull, 0, p);
    }
    let lower = hull.len();
    for &p in points.iter().rev().skip(1) {
        push(&mut hull, lower - 1, p);
    }
    // The upper chain ends on the first point again.
    hull.pop();
    hull
}

/// The shoelace area of a simple polygon, positive when counter-clockwise.
fn polygon_area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
}

/// The convex `polygon` scaled about its centroid so that its nearest edge moves `margin_px`
/// inwards (every other edge moves at least as far); `None` when that leaves nothing.
fn drawn_in(polygon: &[[f64; 2]], margin_px: f64) -> Option<Vec<[f64; 2]>> {
    let n = polygon.len();
    if n < 3 {
        return None;
    }
    let area = polygon_area(polygon);
    let centroid = {
        let (mut cx, mut cy) = (0.0, 0.0);
        for i in 0..n {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            let c = a[0] * b[1] - a[1] * b[0];
            cx += (a[0] + b[0]) * c;
            cy += (a[1] + b[1]) * c;
        }
        [cx / (6.0 * area), cy / (6.0 * area)]
    };
    let nearest_edge = (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            ((centroid[0] - a[0]) * dy - (centroid[1] - a[1]) * dx).abs() / dx.hypot(dy)
        })
        .fold(f64::INFINITY, f64::min);
    let scale = 1.0 - margin_px / nearest_edge;
    (scale > 0.0).then(|| {
        polygon
            .iter()
            .map(|p| {
                [
                    centroid[0] + scale * (p[0] - centroid[0]),
                    centroid[1] + scale * (p[1] - centroid[1]),
                ]
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mask of the pixels whose centres lie inside `polygon`.
    fn mask_of(polygon: &[[f64; 2]], width: usize, height: usize) -> Vec<bool> {
        (0..width * height)
            .map(|i| {
                let p = [(i % width) as f64 + 0.5, (i / width) as f64 + 0.5];
                crate::test_scene::inside(polygon, p)
            })
            .collect()
    }

    #[test]
    fn the_hull_of_a_square_grid_is_its_four_corners() {
        let points: Vec<[f64; 2]> = (0..25)
            .map(|i: i32| [f64::from(i % 5), f64::from(i / 5)])
            .collect();
        let hull = convex_hull(points);
        assert_eq!(hull.len(), 4);
        for corner in [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]] {
            assert!(hull.contains(&corner), "{hull:?}");
        }
        assert!((polygon_area(&hull) - 16.0).abs() < 1e-12);
    }

    /// Against brute force: the hull's vertices are exactly the points that lie in no
    /// triangle (degenerate ones too: segments) of three other points, and every point lies
    /// inside or on the hull. Integer coordinates keep the predicates exact.
    #[test]
    fn the_hull_vertices_are_the_extreme_points() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % 40) as f64
        };
        let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
            (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
        };
        let in_closed_triangle = |p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
            let (d1, d2, d3) = (cross(a, b, p), cross(b, c, p), cross(c, a, p));
            let on_segment = |u: [f64; 2], v: [f64; 2]| {
                cross(u, v, p) == 0.0
                    && p[0] >= u[0].min(v[0])
                    && p[0] <= u[0].max(v[0])
                    && p[1] >= u[1].min(v[1])
                    && p[1] <= u[1].max(v[1])
            };
            if cross(a, b, c) == 0.0 {
                return on_segment(a, b) || on_segment(b, c) || on_segment(a, c);
            }
            (d1 >= 0.0 && d2 >= 0.0 && d3 >= 0.0) || (d1 <= 0.0 && d2 <= 0.0 && d3 <= 0.0)
        };
        for _ in 0..10 {
            let mut points: Vec<[f64; 2]> = (0..24).map(|_| [next(), next()]).collect();
            points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            points.dedup();
            let hull = convex_hull(points.clone());
            let n = points.len();
            let extreme: Vec<[f64; 2]> = (0..n)
                .filter(|&i| {
                    let others: Vec<usize> = (0..n).filter(|&j| j != i).collect();
                    !others.iter().any(|&a| {
                        others.iter().any(|&b| {
                            others.iter().any(|&c| {
                                in_closed_triangle(points[i], points[a], points[b], points[c])
                            })
                        })
                    })
                })
                .map(|i| points[i])
                .collect();
            let mut sorted_hull = hull.clone();
            sorted_hull.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            assert_eq!(sorted_hull, extreme);
            let m = hull.len();
            for p in &points {
                for i in 0..m {
                    assert!(
                        cross(hull[i], hull[(i + 1) % m], *p) >= 0.0,
                        "{p:?} outside {hull:?}"
                    );
                }
            }
            assert!(polygon_area(&hull) > 0.0);
        }
    }

    #[test]
    fn a_quadrilateral_table_away_from_the_border_is_a_candidate() {
        // A table in perspective: wider at the bottom, inside a 400×300 image.
        let table = [[100.0, 60.0], [300.0, 60.0], [340.0, 250.0], [60.0, 250.0]];
        let mask = mask_of(&table, 400, 300);
        let candidate = table_candidate(&mask, 400, 300, 5.0).expect("a table candidate");
        let expected_area = polygon_area(&table).abs();
        assert!((candidate.area_px as f64 - expected_area).abs() < 0.02 * expected_area);
        // Drawn in: inside the table, every vertex at least 5 px from its edges.
        for v in &candidate.polygon {
            assert!(crate::test_scene::inside(&table, *v), "{v:?}");
            for i in 0..4 {
                let (a, b) = (table[i], table[(i + 1) % 4]);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let d = ((v[0] - a[0]) * dy - (v[1] - a[1]) * dx).abs() / dx.hypot(dy);
                assert!(d >= 5.0 - 1e-9, "{v:?} is {d} px from an edge");
            }
        }
    }

    #[test]
    fn a_shirt_shape_a_small_region_and_a_region_at_the_border_are_not_candidates() {
        // A T: body and sleeves, far from convex.
        let shirt = [
            [120.0, 60.0],
            [280.0, 60.0],
            [360.0, 120.0],
            [330.0, 150.0],
            [260.0, 110.0],
            [260.0, 260.0],
            [140.0, 260.0],
            [140.0, 110.0],
            [70.0, 150.0],
            [40.0, 120.0],
        ];
        assert_eq!(
            table_candidate(&mask_of(&shirt, 400, 300), 400, 300, 5.0),
            None
        );
        let small = [
            [150.0, 100.0],
            [250.0, 100.0],
            [250.0, 170.0],
            [150.0, 170.0],
        ];
        assert_eq!(
            table_candidate(&mask_of(&small, 400, 300), 400, 300, 5.0),
            None
        );
        let at_border = [[0.0, 40.0], [300.0, 40.0], [300.0, 260.0], [0.0, 260.0]];
        assert_eq!(
            table_candidate(&mask_of(&at_border, 400, 300), 400, 300, 5.0),
            None
        );
    }
}
