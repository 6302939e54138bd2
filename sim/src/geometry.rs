//! Plain geometry shared by the simulator's modules: points on the table plane as (X, Z) cm,
//! world points as (X, Y, Z) cm (see [`crate::camera`] for the frame).
//!
//! - 2-D: [`mid`], [`lerp`], [`dist`], [`Bounds`] (the bounding box of points), and [`FoldLine`], a line on the table with the side a fold
//!   moves (signed distance, mirror image, the ideal fold of a point).
//! - 3-D: [`dist3`], [`top_view`] (a world point seen from above), and [`segment_distance_cm`],
//!   the distance between two segments (Ericson, Real-Time Collision Detection, 2005,
//!   Sec. 5.1.9), which the arms' crossing test uses.
//!
//! Cost: O(1) per call.

use serde::{Deserialize, Serialize};

/// The midpoint of `a` and `b`.
pub fn mid(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

/// The point a fraction `t` of the way from `a` to `b`.
pub fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// Turns `p` about `centre` by `angle_rad` (clockwise on the screen for positive angles: image
/// y points down).
pub fn turned_about(p: [f64; 2], centre: [f64; 2], angle_rad: f64) -> [f64; 2] {
    let (s, c) = angle_rad.sin_cos();
    let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
    [centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy]
}

/// The distance between `a` and `b`.
pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The distance between the world points `a` and `b`.
pub fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The axis-aligned bounding box of points on the table plane, cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min_cm: [f64; 2],
    pub max_cm: [f64; 2],
}

impl Bounds {
    /// The box of `points`; `None` for none.
    pub fn of(points: &[[f64; 2]]) -> Option<Self> {
        let (first, rest) = points.split_first()?;
        Some(rest.iter().fold(
            Self {
                min_cm: *first,
                max_cm: *first,
            },
            |b, p| Self {
                min_cm: [b.min_cm[0].min(p[0]), b.min_cm[1].min(p[1])],
                max_cm: [b.max_cm[0].max(p[0]), b.max_cm[1].max(p[1])],
            },
        ))
    }

    /// Width and height, cm.
    pub fn size_cm(&self) -> [f64; 2] {
        [
            self.max_cm[0] - self.min_cm[0],
            self.max_cm[1] - self.min_cm[1],
        ]
    }
}

/// A world point seen from above: (X, Z) on the table plane.
pub fn top_view(p: [f64; 3]) -> [f64; 2] {
    [p[0], p[2]]
}

/// A fold line on the table with the side that moves: points with a positive signed distance are
/// lifted over the line and laid down at their mirror image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FoldLine {
    /// A point on the line, (X, Z) cm.
    pub point_cm: [f64; 2],
    /// Unit normal towards the moving side.
    pub normal: [f64; 2],
}

impl FoldLine {
    /// The line through `a` and `b` whose moving side holds `moving`; `None` when `a` and `b`
    /// coincide or `moving` lies on the line.
    pub fn through(a: [f64; 2], b: [f64; 2], moving: [f64; 2]) -> Option<Self> {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        if len.is_nan() || len <= 1e-6 {
            return None;
        }
        let mut normal = [-d[1] / len, d[0] / len];
        let side = (moving[0] - a[0]) * normal[0] + (moving[1] - a[1]) * normal[1];
        if side.is_nan() || side.abs() <= 1e-6 {
            return None;
        }
        if side < 0.0 {
            normal = [-normal[0], -normal[1]];
        }
        Some(Self {
            point_cm: a,
            normal,
        })
    }

    /// Distance from the line, positive on the moving side, cm.
    pub fn signed_distance_cm(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.point_cm[0]) * self.normal[0] + (p[1] - self.point_cm[1]) * self.normal[1]
    }

    /// `p` reflected across the line.
    pub fn mirror(&self, p: [f64; 2]) -> [f64; 2] {
        let d = 2.0 * self.signed_distance_cm(p);
        [p[0] - d * self.normal[0], p[1] - d * self.normal[1]]
    }

    /// `p` after the ideal fold: mirrored when on the moving side, else where it is.
    pub fn fold(&self, p: [f64; 2]) -> [f64; 2] {
        if self.signed_distance_cm(p) > 0.0 {
            self.mirror(p)
        } else {
            p
        }
    }

    /// The foot of the perpendicular from `p`.
    pub fn foot(&self, p: [f64; 2]) -> [f64; 2] {
        let d = self.signed_distance_cm(p);
        [p[0] - d * self.normal[0], p[1] - d * self.normal[1]]
    }
}

/// The distance between the segments p0p1 and q0q1 (Ericson, Real-Time Collision Detection,
/// Sec. 5.1.9: the closest points by clamped parameters).
pub fn segment_distance_cm(p0: [f64; 3], p1: [f64; 3], q0: [f64; 3], q1: [f64; 3]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (d1, d2, r) = (sub(p1, p0), sub(q1, q0), sub(p0, q0));
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    const EPS: f64 = 1e-12;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = dot(d1, r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let mut s = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    let cp = [p0[0] + d1[0] * s, p0[1] + d1[1] * s, p0[2] + d1[2] * s];
    let cq = [q0[0] + d2[0] * t, q0[1] + d2[1] * t, q0[2] + d2[2] * t];
    let d = sub(cp, cq);
    dot(d, d).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fold_line_mirrors_its_moving_side_and_keeps_the_other() {
        // The diagonal X = Z with (1, 0) on the moving side.
        let line = FoldLine::through([0.0, 0.0], [2.0, 2.0], [1.0, 0.0]).unwrap();
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((line.signed_distance_cm([1.0, 0.0]) - h).abs() < 1e-12);
        assert!((line.signed_distance_cm([0.0, 1.0]) + h).abs() < 1e-12);
        let m = line.mirror([3.0, 1.0]);
        assert!(dist(m, [1.0, 3.0]) < 1e-12, "{m:?}");
        assert!(dist(line.fold([3.0, 1.0]), [1.0, 3.0]) < 1e-12);
        assert_eq!(line.fold([1.0, 3.0]), [1.0, 3.0]);
        assert!(dist(line.foot([3.0, 1.0]), [2.0, 2.0]) < 1e-12);
        // No line through one point, nor with the moving point on it.
        assert_eq!(FoldLine::through([1.0, 1.0], [1.0, 1.0], [0.0, 0.0]), None);
        assert_eq!(FoldLine::through([0.0, 0.0], [1.0, 1.0], [3.0, 3.0]), None);
    }

    #[test]
    fn the_small_helpers_agree_with_their_definitions() {
        let (a, b) = ([1.0, -2.0], [4.0, 2.0]);
        assert_eq!(mid(a, b), [2.5, 0.0]);
        assert_eq!(lerp(a, b, 0.0), a);
        assert_eq!(lerp(a, b, 1.0), b);
        assert_eq!(lerp(a, b, 0.5), mid(a, b));
        assert_eq!(dist(a, b), 5.0);
        assert_eq!(dist3([1.0, 2.0, 3.0], [3.0, 5.0, 9.0]), 7.0);
        assert_eq!(top_view([1.0, 2.0, 3.0]), [1.0, 3.0]);
    }

    #[test]
    fn segment_distance_matches_a_brute_force_search() {
        let segments = [
            (
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 0.0],
                [5.0, 3.0, -4.0],
                [5.0, 3.0, 4.0],
            ),
            (
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 0.0],
                [12.0, 1.0, 0.0],
                [20.0, 5.0, 0.0],
            ),
            (
                [0.0, 0.0, 0.0],
                [10.0, 10.0, 0.0],
                [0.0, 1.0, 0.0],
                [10.0, 11.0, 0.0],
            ),
            (
                [1.0, 2.0, 3.0],
                [1.0, 2.0, 3.0],
                [-4.0, 0.0, 7.0],
                [6.0, -3.0, 2.0],
            ),
            (
                [-3.0, 5.0, 1.0],
                [8.0, -2.0, 4.0],
                [2.0, 2.0, -6.0],
                [-1.0, 9.0, 5.0],
            ),
        ];
        for (p0, p1, q0, q1) in segments {
            let at = |a: [f64; 3], b: [f64; 3], u: f64| {
                std::array::from_fn(|k| a[k] + u * (b[k] - a[k]))
            };
            let mut best = f64::INFINITY;
            const N: usize = 400;
            for i in 0..=N {
                for j in 0..=N {
                    let p: [f64; 3] = at(p0, p1, i as f64 / N as f64);
                    let q: [f64; 3] = at(q0, q1, j as f64 / N as f64);
                    best = best.min(dist3(p, q));
                }
            }
            let d = segment_distance_cm(p0, p1, q0, q1);
            assert!(
                d <= best + 1e-9 && best - d < 0.05,
                "{d} vs brute force {best}"
            );
        }
        // Hand-computed: the first pair passes 3 cm apart above (5, 0, 0).
        assert!(
            (segment_distance_cm(segments[0].0, segments[0].1, segments[0].2, segments[0].3) - 3.0)
                .abs()
                < 1e-12
        );
    }
}
