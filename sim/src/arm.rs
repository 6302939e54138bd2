//! The robot's arms: fixed bases beside the table, each a planar two-link arm on a vertical
//! turntable axis (a planar-plus-height arm), with the analytic inverse kinematics that places
//! the gripper at a point, and the tests a fold plan must pass: every gripper point within reach,
//! and the two arms never crossing.
//!
//! The paper's robot (Stria et al. 2014, Sec. 1) has two Motoman MA1400 arms, 1.4 m reach each.
//! Here an arm turns about the vertical axis through its base, and its upper arm and forearm
//! (equal links, together the reach) move in the vertical plane through the base and the
//! gripper, elbow up. That plane's top view is the segment from the base to the gripper, so two
//! arms cross exactly when those segments intersect.
//!
//! Cost: O(1) per pose.

use serde::{Deserialize, Serialize};

/// One arm's fixed geometry (world frame, cm: X, Z on the table plane, Y up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmParams {
    /// Where the turntable axis meets the table plane, (X, Z) in cm.
    pub base_cm: [f64; 2],
    /// Shoulder joint height above the table top, cm.
    pub shoulder_height_cm: f64,
    /// Upper arm plus forearm, cm (the MA1400's 1.4 m by default).
    pub reach_cm: f64,
}

/// Where an arm's joints are for one gripper point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    pub base_cm: [f64; 3],
    pub shoulder_cm: [f64; 3],
    pub elbow_cm: [f64; 3],
    pub gripper_cm: [f64; 3],
}

/// A gripper point the arm cannot reach.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "the point ({:.1}, {:.1}, {:.1}) cm is {distance_cm:.1} cm from the shoulder, beyond the \
     {reach_cm:.0} cm reach", point_cm[0], point_cm[1], point_cm[2]
)]
pub struct Unreachable {
    pub point_cm: [f64; 3],
    pub distance_cm: f64,
    pub reach_cm: f64,
}

impl ArmParams {
    pub fn shoulder_cm(&self) -> [f64; 3] {
        [self.base_cm[0], self.shoulder_height_cm, self.base_cm[1]]
    }

    /// The joints that put the gripper at `point_cm` (elbow up), or why not.
    pub fn pose(&self, point_cm: [f64; 3]) -> Result<ArmPose, Unreachable> {
        let shoulder = self.shoulder_cm();
        let horizontal = [point_cm[0] - shoulder[0], point_cm[2] - shoulder[2]];
        let r = horizontal[0].hypot(horizontal[1]);
        let v = point_cm[1] - shoulder[1];
        let d = r.hypot(v);
        if d > self.reach_cm {
            return Err(Unreachable {
                point_cm,
                distance_cm: d,
                reach_cm: self.reach_cm,
            });
        }
        let link = self.reach_cm / 2.0;
        // Unit horizontal direction towards the point (any, straight above the shoulder).
        let u = if r > 1e-9 {
            [horizontal[0] / r, horizontal[1] / r]
        } else {
            [1.0, 0.0]
        };
        // Law of cosines with equal links: the upper arm leans `alpha` above the line to the point.
        let phi = v.atan2(r);
        let alpha = if d > 1e-9 {
            (d / (2.0 * link)).clamp(-1.0, 1.0).acos()
        } else {
            std::f64::consts::FRAC_PI_2
        };
        let (s, c) = (phi + alpha).sin_cos();
        let elbow = [
            shoulder[0] + link * c * u[0],
            shoulder[1] + link * s,
            shoulder[2] + link * c * u[1],
        ];
        Ok(ArmPose {
            base_cm: [self.base_cm[0], 0.0, self.base_cm[1]],
            shoulder_cm: shoulder,
            elbow_cm: elbow,
            gripper_cm: point_cm,
        })
    }
}

/// Whether two arms holding their grippers at `a` and `b` cross: their top-view segments from
/// base to gripper intersect.
pub fn arms_cross(arms: &[ArmParams; 2], a: [f64; 3], b: [f64; 3]) -> bool {
    segments_intersect(arms[0].base_cm, [a[0], a[2]], arms[1].base_cm, [b[0], b[2]])
}

/// Whether the closed segments pq and rs share a point (collinear overlaps included).
pub fn segments_intersect(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let on_segment = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        c[0] >= a[0].min(b[0])
            && c[0] <= a[0].max(b[0])
            && c[1] >= a[1].min(b[1])
            && c[1] <= a[1].max(b[1])
    };
    let (d1, d2) = (orient(r, s, p), orient(r, s, q));
    let (d3, d4) = (orient(p, q, r), orient(p, q, s));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on_segment(r, s, p))
        || (d2 == 0.0 && on_segment(r, s, q))
        || (d3 == 0.0 && on_segment(p, q, r))
        || (d4 == 0.0 && on_segment(p, q, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> ArmParams {
        ArmParams {
            base_cm: [10.0, 70.0],
            shoulder_height_cm: 30.0,
            reach_cm: 140.0,
        }
    }

    fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
        (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
    }

    #[test]
    fn the_pose_has_links_of_half_the_reach_in_the_vertical_plane_through_the_target() {
        let arm = arm();
        for target in [
            [0.0, 2.0, 0.0],
            [-40.0, 30.0, -50.0],
            [10.0, 30.0, 70.0],
            [60.0, -10.0, 20.0],
        ] {
            let pose = arm.pose(target).unwrap();
            assert!((distance(pose.shoulder_cm, pose.elbow_cm) - 70.0).abs() < 1e-9);
            assert!((distance(pose.elbow_cm, pose.gripper_cm) - 70.0).abs() < 1e-9);
            // The elbow lies in the vertical plane through the base and the target.
            let to_target = [target[0] - 10.0, target[2] - 70.0];
            let to_elbow = [pose.elbow_cm[0] - 10.0, pose.elbow_cm[2] - 70.0];
            let cross = to_target[0] * to_elbow[1] - to_target[1] * to_elbow[0];
            assert!(cross.abs() < 1e-6, "{target:?}: {cross}");
            // Elbow up: above the line from the shoulder to the target.
            let along = |p: [f64; 3]| {
                let t = ((p[0] - 10.0) * to_target[0] + (p[2] - 70.0) * to_target[1])
                    / (to_target[0].hypot(to_target[1]).max(1e-9));
                (t, p[1])
            };
            let (te, ye) = along(pose.elbow_cm);
            let (tt, yt) = along(target);
            let y_line = 30.0 + (yt - 30.0) * te / tt.max(1e-9);
            assert!(ye > y_line, "{target:?}");
        }
    }

    #[test]
    fn points_beyond_the_reach_are_unreachable_and_those_within_are_not() {
        let arm = arm();
        // 140 cm from the shoulder along −Z at shoulder height, then a millimetre more.
        assert!(arm.pose([10.0, 30.0, 70.0 - 139.9]).is_ok());
        let e = arm.pose([10.0, 30.0, 70.0 - 140.1]).unwrap_err();
        assert!((e.distance_cm - 140.1).abs() < 1e-9);
        // At table height the horizontal reach shrinks by Pythagoras: √(140² − 30²) ≈ 136.7.
        assert!(arm.pose([10.0, 0.0, 70.0 - 136.6]).is_ok());
        assert!(arm.pose([10.0, 0.0, 70.0 - 136.8]).is_err());
    }

    #[test]
    fn arms_cross_when_their_top_view_segments_intersect() {
        let arms = [
            ArmParams {
                base_cm: [-20.0, 70.0],
                ..arm()
            },
            ArmParams {
                base_cm: [20.0, 70.0],
                ..arm()
            },
        ];
        // Left arm to the left, right arm to the right: no crossing.
        assert!(!arms_cross(&arms, [-30.0, 0.0, 0.0], [30.0, 0.0, 0.0]));
        // Swapped: the segments cross in front of the bases.
        assert!(arms_cross(&arms, [30.0, 0.0, 0.0], [-30.0, 0.0, 0.0]));
        // Both to the same side, one behind the other along the same ray: they overlap.
        assert!(arms_cross(&arms, [-60.0, 0.0, 70.0], [-100.0, 0.0, 70.0]));
        // Parallel and apart.
        assert!(!arms_cross(&arms, [-20.0, 0.0, 0.0], [20.0, 0.0, 0.0]));
    }
}
