//! Landmark refinement by edge-line intersection (beyond the paper).
//!
//! A matched polygon vertex is a contour pixel, and the contour near a corner is the least
//! reliable part of it: anti-aliasing, the contact shadow and the smoothness term round convex
//! corners and close the tip of a narrow wedge (an armpit, the crotch of pants with legs close
//! together) by several pixels. The edges on either side are long and straight, so each is fitted
//! by a total-least-squares line over the middle of the contour run it spans (its ends, where
//! the contour bends, are left out), moved out by the half pixel row by which boundary pixel
//! centres lie inside the true edge (which matters: at a wedge of half-angle α, a shift δ of
//! both sides moves their intersection by δ / sin α), and the landmark moves to the lines'
//! intersection when the two lines meet at a clear angle and the intersection is near the
//! vertex.
//!
//! Cost: O(L) for all landmarks (each contour point is in at most two fits).

use crate::polygon_approximation::Point;

/// Share of an edge's contour run, at each end, left out of its line fit.
const END_FRACTION: f64 = 0.2;
/// Fewest contour points a line fit uses.
const MIN_FIT_POINTS: usize = 5;
/// The lines must meet at least this far from parallel.
const MIN_ANGLE_RAD: f64 = 0.08;
/// The intersection may move the landmark by at most this share of the shorter side.
const MAX_MOVE_FRACTION: f64 = 1.0;
/// Polygon edges spanning fewer contour steps than this belong to the corner, not its sides.
pub const SHORT_EDGE_POINTS: usize = 16;
/// At most this many short edges on each side join the corner.
const MAX_CORNER_EDGES: usize = 3;

/// A line through `point` with unit `direction`.
#[derive(Debug, Clone, Copy)]
struct Line {
    point: Point,
    direction: Point,
}

/// The total-least-squares line of the contour points from index `from` to `to` (cyclic,
/// forward), its ends trimmed; `None` if too few points remain.
fn fit_edge(contour: &[Point], from: usize, to: usize) -> Option<Line> {
    let len = contour.len();
    let span = (to + len - from) % len;
    let trim = (span as f64 * END_FRACTION).round() as usize;
    let count = span.checked_sub(2 * trim)?;
    if count < MIN_FIT_POINTS {
        return None;
    }
    let points = (0..count).map(|k| contour[(from + trim + k) % len]);
    let n = count as f64;
    let (mut mx, mut my) = (0.0, 0.0);
    for p in points.clone() {
        mx += p[0];
        my += p[1];
    }
    mx /= n;
    my /= n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    // Principal direction of the 2×2 scatter matrix, oriented along the contour.
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let mut direction = [angle.cos(), angle.sin()];
    let (a, b) = (contour[from % len], contour[to % len]);
    if direction[0] * (b[0] - a[0]) + direction[1] * (b[1] - a[1]) < 0.0 {
        direction = [-direction[0], -direction[1]];
    }
    // Contour points are centres of the garment's boundary pixels, which lie inside the true
    // edge by half a pixel row on average: move the line out (the outward normal of a
    // clockwise contour in image coordinates is (dy, −dx)).
    let normal = [direction[1], -direction[0]];
    let offset = 0.5 * normal[0].abs().max(normal[1].abs());
    Some(Line {
        point: [mx + offset * normal[0], my + offset * normal[1]],
        direction,
    })
}

fn intersect(a: Line, b: Line) -> Option<Point> {
    let cross = a.direction[0] * b.direction[1] - a.direction[1] * b.direction[0];
    if cross.abs() < MIN_ANGLE_RAD.sin() {
        return None;
    }
    let d = [b.point[0] - a.point[0], b.point[1] - a.point[1]];
    let t = (d[0] * b.direction[1] - d[1] * b.direction[0]) / cross;
    Some([
        a.point[0] + t * a.direction[0],
        a.point[1] + t * a.direction[1],
    ])
}

/// The refined position of the polygon vertex `polygon[k]` (contour indices, clockwise).
///
/// The corner is the vertex with the polygon's short edges (fewer than [`SHORT_EDGE_POINTS`]
/// contour steps) next to it, which is how the approximation spends vertices on a rounded or
/// cut-off tip; its sides are the first long edges on either side.
pub fn refine_landmark(contour: &[Point], polygon: &[usize], k: usize) -> Point {
    let n = polygon.len();
    let len = contour.len();
    let steps = |a: usize, b: usize| (polygon[b] + len - polygon[a]) % len;
    let (mut first, mut last) = (k, k);
    for _ in 0..MAX_CORNER_EDGES {
        let previous = (first + n - 1) % n;
        if steps(previous, first) >= SHORT_EDGE_POINTS || previous == last {
            break;
        }
        first = previous;
    }
    for _ in 0..MAX_CORNER_EDGES {
        let next = (last + 1) % n;
        if steps(last, next) >= SHORT_EDGE_POINTS || next == first {
            break;
        }
        last = next;
    }
    let (before, after) = ((first + n - 1) % n, (last + 1) % n);
    refine_corner(
        contour,
        polygon[before],
        polygon[first],
        polygon[k],
        polygon[last],
        polygon[after],
    )
}

/// The corner at contour index `vertex` whose sides run from `previous` to `first` and from
/// `last` to `next`.
fn refine_corner(
    contour: &[Point],
    previous: usize,
    first: usize,
    vertex: usize,
    last: usize,
    next: usize,
) -> Point {
    let at = contour[vertex];
    let (Some(before), Some(after)) = (
        fit_edge(contour, previous, first),
        fit_edge(contour, last, next),
    ) else {
        return at;
    };
    let Some(corner) = intersect(before, after) else {
        return at;
    };
    let length = |a: Point, b: Point| (a[0] - b[0]).hypot(a[1] - b[1]);
    let shorter =
        length(contour[previous], contour[first]).min(length(contour[last], contour[next]));
    if length(corner, at) <= MAX_MOVE_FRACTION * shorter {
        corner
    } else {
        at
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integer points along a polyline.
    fn raster(corners: &[Point]) -> Vec<Point> {
        let mut out = Vec::new();
        for k in 0..corners.len() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            let steps = (b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize;
            for s in 0..steps {
                let t = s as f64 / steps as f64;
                out.push([
                    (a[0] + t * (b[0] - a[0])).round(),
                    (a[1] + t * (b[1] - a[1])).round(),
                ]);
            }
        }
        out
    }

    #[test]
    fn a_truncated_wedge_tip_is_extended_to_the_apex() {
        use crate::moore_tracing::trace_outer_contour;
        // A garment (pixel centres inside the polygon) with a narrow notch from below whose
        // apex is (100, 60); the segmentation has closed the notch's last 12 px.
        let outline: [Point; 7] = [
            [20.0, 20.0],
            [180.0, 20.0],
            [180.0, 180.0],
            [112.0, 180.0],
            [100.0, 60.0],
            [88.0, 180.0],
            [20.0, 180.0],
        ];
        let apex = outline[4];
        let (w, h) = (200, 200);
        let mask: Vec<bool> = (0..w * h)
            .map(|i| {
                let p = [(i % w) as f64 + 0.5, (i / w) as f64 + 0.5];
                crate::test_scene::inside(&outline, p)
                    || (p[1] < apex[1] + 12.0
                        && p[1] > apex[1] - 1.0
                        && (p[0] - apex[0]).abs() < 3.0)
            })
            .collect();
        let contour: Vec<Point> = trace_outer_contour(&mask, w, h)
            .unwrap()
            .iter()
            .map(|p| [f64::from(p[0]) + 0.5, f64::from(p[1]) + 0.5])
            .collect();
        let nearest = |q: Point| {
            (0..contour.len())
                .min_by(|&a, &b| {
                    let d = |i: usize| (contour[i][0] - q[0]).hypot(contour[i][1] - q[1]);
                    d(a).total_cmp(&d(b))
                })
                .unwrap()
        };
        // The approximation's vertex sits on the closed-up tip, its neighbours down the sides.
        let mut polygon = vec![
            nearest([0.0, 0.0]),
            nearest([112.0, 180.0]),
            nearest([100.0, 72.0]),
            nearest([88.0, 180.0]),
        ];
        polygon.sort_unstable();
        let k = polygon
            .iter()
            .position(|&i| i == nearest([100.0, 72.0]))
            .unwrap();
        let vertex = contour[polygon[k]];
        assert!((vertex[0] - apex[0]).hypot(vertex[1] - apex[1]) > 10.0);
        let refined = refine_landmark(&contour, &polygon, k);
        assert!(
            (refined[0] - apex[0]).hypot(refined[1] - apex[1]) < 1.5,
            "apex {apex:?}, refined {refined:?}"
        );
    }

    #[test]
    fn a_straight_run_is_left_alone() {
        let contour = raster(&[[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [0.0, 50.0]]);
        let find = |q: Point| contour.iter().position(|p| *p == q).unwrap();
        let polygon = vec![
            find([0.0, 0.0]),
            find([50.0, 0.0]),
            find([100.0, 0.0]),
            find([100.0, 50.0]),
            find([0.0, 50.0]),
        ];
        assert_eq!(refine_landmark(&contour, &polygon, 1), [50.0, 0.0]);
        // A true corner stays within a pixel of itself.
        let corner = refine_landmark(&contour, &polygon, 2);
        assert!((corner[0] - 100.0).hypot(corner[1]) < 1.0, "{corner:?}");
    }
}
