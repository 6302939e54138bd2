//! The g-fold gripper trajectory (van den Berg, Miller, Goldberg, Abbeel, "Gravity-based robotic
//! cloth folding", WAFR 2010): the grasped points travel over the fold line in the vertical
//! planes perpendicular to it, so that the flap between the line and the grippers always hangs
//! straight down from them onto the table and the part beyond the line never moves.
//!
//! For a grasp point at distance `d` from the line, with the gripper at signed horizontal
//! distance `x` from the line and height `y`, the flap lies on the table from the line to `x` and
//! hangs from there up to the gripper: `|x| + y = d`. The gripper therefore rises at 45° from the
//! grasp to the point `d` above the line and descends at 45° to the mirror image (a half circle
//! of radius `d` would hold the flap taut as a chord, its sag pulling the crease and the fixed
//! part after it). All grasps of one fold share the turning angle θ (the gripper sits at polar
//! angle θ about the line, on the triangle), so two grippers keep the flap's shape. θ follows a
//! smooth-step in time (zero speed at both ends); the duration is set by the farthest grasp's
//! path length 2√2·d and the mean gripper speed. Heights are added to the grasp height, blended
//! to the release height. On the way down the path is stretched out by a fraction `overshoot` of
//! `d`, so that the grippers let go beyond the mirror image (or, negative, short of it). Cloth is
//! longer than its top view: the wrinkles of a spread garment straighten as the flap hangs, and
//! the crease bends with a radius, so grippers that let go at the mirror image leave the crease
//! a little onto the moving side, and the whole flap lands short of its place by about twice the
//! crease's offset.
//!
//! The grippers turn with the flap: about the line's direction by θ ([`GFold::turn`]), so the
//! cloth they hold turns over as the flap does and lands mirrored, its layers upside down. A
//! pinch is a hinge about which cloth turns freely; a grip held unturned would lay the cloth
//! beyond the grasp point back over the flap and drag the crease after it.
//!
//! Cost: O(1) per evaluated point.

use crate::cloth_world::Turn;
use crate::geometry::{FoldLine, top_view};

/// The motion of one fold's grippers.
#[derive(Debug, Clone, PartialEq)]
pub struct GFold {
    pub line: FoldLine,
    /// Where each gripper closes, world cm (X, Y, Z).
    pub starts_cm: Vec<[f64; 3]>,
    /// Gripper height above the table where the flap is let go, cm.
    pub release_height_cm: f64,
    /// How far inside the triangle the path runs at its apex, as a fraction of `d` (slack for a
    /// flap too stiff to bend sharply at the table).
    pub slack: f64,
    /// How far beyond the mirror image the grippers let go, as a fraction of `d` (negative:
    /// short of it).
    pub overshoot: f64,
    pub duration_secs: f64,
}

impl GFold {
    /// The fold of `starts_cm` over `line` with the farthest grasp moving at a mean
    /// `speed_cm_per_s` along its arc.
    pub fn new(
        line: FoldLine,
        starts_cm: Vec<[f64; 3]>,
        release_height_cm: f64,
        slack: f64,
        overshoot: f64,
        speed_cm_per_s: f64,
    ) -> Self {
        let farthest_cm = starts_cm
            .iter()
            .map(|&s| line.signed_distance_cm(top_view(s)).abs())
            .fold(0.0, f64::max);
        let duration_secs =
            (2.0 * std::f64::consts::SQRT_2 * farthest_cm / speed_cm_per_s).max(0.25);
        Self {
            line,
            starts_cm,
            release_height_cm,
            slack,
            overshoot,
            duration_secs,
        }
    }

    /// The turning angle at `t_secs`, 0 at the grasp and π at the release.
    pub fn angle_rad(&self, t_secs: f64) -> f64 {
        let s = (t_secs / self.duration_secs).clamp(0.0, 1.0);
        std::f64::consts::PI * s * s * (3.0 - 2.0 * s)
    }

    /// The grippers' turn at `t_secs` from their grasp: the turning angle about the line's
    /// direction, so that the cloth they hold turns over with the flap and lands mirrored.
    pub fn turn(&self, t_secs: f64) -> Turn {
        let n = self.line.normal;
        Turn {
            axis: [-n[1], 0.0, n[0]],
            angle_rad: self.angle_rad(t_secs),
        }
    }

    /// Gripper `k`'s position at `t_secs` after the grasp.
    pub fn position_cm(&self, k: usize, t_secs: f64) -> [f64; 3] {
        let start = self.starts_cm[k];
        let theta = self.angle_rad(t_secs);
        let foot = self.line.foot(top_view(start));
        let radial = [start[0] - foot[0], start[2] - foot[1]];
        let d = radial[0].hypot(radial[1]);
        let (s, c) = theta.sin_cos();
        // The triangle |x| + y = d in polar form about the line: r(θ) = d / (|cos θ| + sin θ),
        // drawn in by the slack at the apex and, past it, stretched by `overshoot` towards the
        // release.
        let stretched = if c < 0.0 {
            1.0 + self.overshoot * c * c
        } else {
            1.0
        };
        let r = (1.0 - self.slack * s) / (c.abs() + s) * stretched;
        let frac = theta / std::f64::consts::PI;
        let height = start[1] * (1.0 - frac) + self.release_height_cm * frac + r * d * s;
        [
            foot[0] + r * c * radial[0],
            height,
            foot[1] + r * c * radial[1],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grippers_rise_and_fall_at_45_degrees_over_the_line_and_end_at_the_mirror_image() {
        let line = FoldLine::through([0.0, 0.0], [1.0, 1.0], [1.0, 0.0]).unwrap();
        let starts = vec![[10.0, 0.4, 0.0], [3.0, 0.4, -1.0]];
        let fold = GFold::new(line, starts.clone(), 1.5, 0.0, 0.0, 20.0);
        // The farthest grasp is 10/√2 from the line; its path is 2√2 · 7.07 = 20 cm long: 1 s.
        assert!((fold.duration_secs - 1.0).abs() < 1e-12);
        for (k, start) in starts.iter().enumerate() {
            let p0 = fold.position_cm(k, 0.0);
            assert!((0..3).all(|i| (p0[i] - start[i]).abs() < 1e-12));
            let end = fold.position_cm(k, fold.duration_secs);
            let mirrored = line.mirror([start[0], start[2]]);
            assert!((end[0] - mirrored[0]).abs() < 1e-9 && (end[2] - mirrored[1]).abs() < 1e-9);
            assert!((end[1] - 1.5).abs() < 1e-9);
            let r = line.signed_distance_cm([start[0], start[2]]);
            for i in 1..20 {
                let t = fold.duration_secs * f64::from(i) / 20.0;
                let p = fold.position_cm(k, t);
                // On the g-fold triangle |x| + y = r about the line (heights above the
                // interpolated grasp/release height), in the plane perpendicular to it.
                let frac = fold.angle_rad(t) / std::f64::consts::PI;
                let base = start[1] * (1.0 - frac) + 1.5 * frac;
                let across = line.signed_distance_cm([p[0], p[2]]);
                assert!((across.abs() + (p[1] - base) - r).abs() < 1e-9);
                // Never farther from the crease than the flap is long.
                assert!(across.hypot(p[1] - base) <= r + 1e-9);
                let foot = line.foot([p[0], p[2]]);
                let start_foot = line.foot([start[0], start[2]]);
                assert!((foot[0] - start_foot[0]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn an_overshoot_ends_that_fraction_of_the_distance_beyond_the_mirror_image() {
        let line = FoldLine::through([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]).unwrap();
        let start = [20.0, 0.3, 5.0];
        let at_mirror = GFold::new(line, vec![start], 1.0, 0.1, 0.0, 30.0);
        // 20 cm from the line: let go 23 cm beyond it, or 17 cm when short, on the same
        // perpendicular.
        for (overshoot, end_x) in [(0.15, -23.0), (-0.15, -17.0)] {
            let fold = GFold::new(line, vec![start], 1.0, 0.1, overshoot, 30.0);
            assert_eq!(fold.duration_secs, at_mirror.duration_secs);
            let end = fold.position_cm(0, fold.duration_secs);
            assert!(
                (end[0] - end_x).abs() < 1e-9 && (end[2] - 5.0).abs() < 1e-9,
                "{end:?}"
            );
            assert!((end[1] - 1.0).abs() < 1e-9);
            // The way up, to the apex, is the same; the way down is farther out (higher and
            // farther across) with an overshoot, nearer in with a short release.
            for i in 0..=40 {
                let t = fold.duration_secs * f64::from(i) / 40.0;
                let (a, b) = (at_mirror.position_cm(0, t), fold.position_cm(0, t));
                if fold.angle_rad(t) <= std::f64::consts::FRAC_PI_2 {
                    assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-12));
                } else {
                    let out = overshoot.signum();
                    assert!(out * (a[0] - b[0]) >= -1e-12 && out * (b[1] - a[1]) >= -1e-12);
                }
            }
        }
    }

    #[test]
    fn the_grippers_turn_over_with_the_flap_so_what_they_hold_lands_mirrored() {
        let line = FoldLine::through([2.0, -1.0], [5.0, 3.0], [10.0, 0.0]).unwrap();
        let fold = GFold::new(line, vec![[12.0, 0.3, 1.0]], 1.0, 0.1, 0.0, 30.0);
        let offsets = [[1.5, 0.2, -0.7], [-0.4, -0.3, 2.0], [0.0, 1.0, 0.0]];
        let n = line.normal;
        for o in offsets {
            assert_eq!(fold.turn(0.0).apply(o), o);
            // At the end: the top view of the offset mirrored across the line (the mirror of
            // a point near the grasp, less the grasp's mirror), its height upside down.
            let end = fold.turn(fold.duration_secs).apply(o);
            let (p, g) = ([12.0 + o[0], 1.0 + o[2]], [12.0, 1.0]);
            let (mp, mg) = (line.mirror(p), line.mirror(g));
            assert!((end[0] - (mp[0] - mg[0])).abs() < 1e-9, "{end:?}");
            assert!((end[2] - (mp[1] - mg[1])).abs() < 1e-9, "{end:?}");
            assert!((end[1] + o[1]).abs() < 1e-9, "{end:?}");
        }
        // Half way, over the line: cloth that lay farther out on the flap stands straight up.
        let up = fold.turn(fold.duration_secs / 2.0).apply([n[0], 0.0, n[1]]);
        assert!(up[0].abs() < 1e-9 && (up[1] - 1.0).abs() < 1e-9 && up[2].abs() < 1e-9);
    }

    #[test]
    fn the_angle_rises_smoothly_from_zero_to_pi() {
        let line = FoldLine::through([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]).unwrap();
        let fold = GFold::new(line, vec![[20.0, 0.3, 0.0]], 1.0, 0.2, 0.0, 30.0);
        let dt = fold.duration_secs / 1000.0;
        let mut last = 0.0;
        for i in 1..=1000 {
            let a = fold.angle_rad(f64::from(i) * dt);
            assert!(a >= last);
            last = a;
        }
        assert!((last - std::f64::consts::PI).abs() < 1e-12);
        // Zero speed at both ends: the first and last steps turn far less than the mean.
        let mean_step = std::f64::consts::PI / 1000.0;
        assert!(fold.angle_rad(dt) < 0.01 * mean_step);
        assert!(std::f64::consts::PI - fold.angle_rad(fold.duration_secs - dt) < 0.01 * mean_step);
        // With 20 % slack the apex is 0.8 d above the line: 16 cm over the 0.3 → 1 cm base.
        let apex = fold.position_cm(0, fold.duration_secs / 2.0);
        assert!(
            apex[0].abs() < 1e-9 && (apex[1] - (0.65 + 16.0)).abs() < 1e-9,
            "{apex:?}"
        );
    }
}
