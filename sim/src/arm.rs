//! The robot's arms: fixed bases beside the table, each a planar two-link arm on a vertical
//! turntable axis (a planar-plus-height arm), with the analytic inverse kinematics that places
//! the gripper at a point, and the tests a fold plan must pass: every gripper point within reach,
//! and the two arms never crossing.
//!
//! The paper's robot (Stria et al. 2014, Sec. 1) has two Motoman MA1400 arms, 1.4 m reach each.
//! Here an arm turns about the vertical axis through its base, and its upper arm and forearm
//! (equal links, together the reach) move in the vertical plane through the base and the
//! wrist, elbow up; the gripper hangs straight down from the wrist by the tool length, as a
//! gripper closing on cloth on a table does. (Without the tool link a point near the base puts
//! the elbow out beyond the gripper, and two arms grasping side by side there meet at their
//! elbows.) Links are segments; two arms cross when a link of one comes within the
//! clearance of a link of the other (segment–segment distance, Ericson 2005, Sec. 5.1.9).
//!
//! Cost: O(1) per pose and per crossing test.

use serde::{Deserialize, Serialize};

pub use crate::geometry::segment_distance_cm;

/// The two arms' names, by index: the left arm first.
pub const ARM_NAMES: [&str; 2] = ["left", "right"];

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
    /// From the wrist down to the gripper's grasp point, cm.
    pub tool_length_cm: f64,
}

/// Where an arm's joints are for one gripper point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    pub base_cm: [f64; 3],
    pub shoulder_cm: [f64; 3],
    pub elbow_cm: [f64; 3],
    pub wrist_cm: [f64; 3],
    pub gripper_cm: [f64; 3],
}

/// A gripper point the arm cannot reach.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "the point ({:.1}, {:.1}, {:.1}) cm puts the wrist {distance_cm:.1} cm from the shoulder, \
     beyond the {reach_cm:.0} cm reach", point_cm[0], point_cm[1], point_cm[2]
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
        let wrist = [point_cm[0], point_cm[1] + self.tool_length_cm, point_cm[2]];
        let horizontal = [wrist[0] - shoulder[0], wrist[2] - shoulder[2]];
        let r = horizontal[0].hypot(horizontal[1]);
        let v = wrist[1] - shoulder[1];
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
            wrist_cm: wrist,
            gripper_cm: point_cm,
        })
    }
}

impl ArmPose {
    /// The joints from the base to the gripper.
    pub fn joints(&self) -> [[f64; 3]; 5] {
        [
            self.base_cm,
            self.shoulder_cm,
            self.elbow_cm,
            self.wrist_cm,
            self.gripper_cm,
        ]
    }

    /// The links as segments: base–shoulder, shoulder–elbow, elbow–wrist, wrist–gripper.
    pub fn links(&self) -> [[[f64; 3]; 2]; 4] {
        let j = self.joints();
        std::array::from_fn(|k| [j[k], j[k + 1]])
    }
}

/// Whether two arms cross: some link of one comes within `clearance_cm` of a link of the other
/// (the links' thickness plus a margin).
pub fn arms_cross(a: &ArmPose, b: &ArmPose, clearance_cm: f64) -> bool {
    a.links().iter().any(|p| {
        b.links()
            .iter()
            .any(|q| segment_distance_cm(p[0], p[1], q[0], q[1]) < clearance_cm)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::dist3;

    fn arm() -> ArmParams {
        ArmParams {
            base_cm: [10.0, 70.0],
            shoulder_height_cm: 30.0,
            reach_cm: 140.0,
            tool_length_cm: 20.0,
        }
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
            // The gripper at the target, the wrist 20 cm straight above it.
            assert_eq!(pose.gripper_cm, target);
            let wrist = [target[0], target[1] + 20.0, target[2]];
            assert!(dist3(pose.wrist_cm, wrist) < 1e-12);
            assert!((dist3(pose.shoulder_cm, pose.elbow_cm) - 70.0).abs() < 1e-9);
            assert!((dist3(pose.elbow_cm, pose.wrist_cm) - 70.0).abs() < 1e-9);
            // The elbow lies in the vertical plane through the base and the target.
            let to_target = [target[0] - 10.0, target[2] - 70.0];
            let to_elbow = [pose.elbow_cm[0] - 10.0, pose.elbow_cm[2] - 70.0];
            let cross = to_target[0] * to_elbow[1] - to_target[1] * to_elbow[0];
            assert!(cross.abs() < 1e-6, "{target:?}: {cross}");
            // Elbow up: above the line from the shoulder to the wrist.
            let along = |p: [f64; 3]| {
                let t = ((p[0] - 10.0) * to_target[0] + (p[2] - 70.0) * to_target[1])
                    / (to_target[0].hypot(to_target[1]).max(1e-9));
                (t, p[1])
            };
            let (te, ye) = along(pose.elbow_cm);
            let (tt, yt) = along(wrist);
            let y_line = 30.0 + (yt - 30.0) * te / tt.max(1e-9);
            assert!(ye > y_line, "{target:?}");
        }
    }

    #[test]
    fn points_beyond_the_reach_are_unreachable_and_those_within_are_not() {
        let arm = arm();
        // The wrist 140 cm from the shoulder along −Z at shoulder height (the gripper 20 cm
        // below), then a millimetre more.
        assert!(arm.pose([10.0, 10.0, 70.0 - 139.9]).is_ok());
        let e = arm.pose([10.0, 10.0, 70.0 - 140.1]).unwrap_err();
        assert!((e.distance_cm - 140.1).abs() < 1e-9);
        // At table height the wrist is 10 cm below the shoulder, so the horizontal reach
        // shrinks by Pythagoras: √(140² − 10²) ≈ 139.64.
        assert!(arm.pose([10.0, 0.0, 70.0 - 139.6]).is_ok());
        assert!(arm.pose([10.0, 0.0, 70.0 - 139.7]).is_err());
    }

    #[test]
    fn arms_cross_when_their_links_meet() {
        let left = ArmParams {
            base_cm: [-20.0, 70.0],
            ..arm()
        };
        let right = ArmParams {
            base_cm: [20.0, 70.0],
            ..arm()
        };
        let cross = |a: [f64; 3], b: [f64; 3]| {
            arms_cross(&left.pose(a).unwrap(), &right.pose(b).unwrap(), 10.0)
        };
        // Each arm to its own side: apart.
        assert!(!cross([-30.0, 0.0, 0.0], [30.0, 0.0, 0.0]));
        // Swapped: by symmetry the arms meet over X = 0 at the same height.
        assert!(cross([30.0, 0.0, 0.0], [-30.0, 0.0, 0.0]));
        // Both along the line of the bases: the right arm's upper arm cuts the left one's.
        assert!(cross([-60.0, 0.0, 70.0], [-100.0, 0.0, 70.0]));
        // Parallel, 40 cm apart everywhere.
        assert!(!cross([-20.0, 0.0, 0.0], [20.0, 0.0, 0.0]));
    }

    #[test]
    fn the_tool_link_keeps_the_elbows_of_arms_grasping_side_by_side_near_their_bases_apart() {
        // The default robot (bases at X = ±45, Z = 70, shoulders 40 cm up) grasping a shirt's
        // bottom corners 30 cm apart, 36 cm in front of the bases. With the gripper on the
        // forearm's end the steep reach down puts each elbow out beyond its gripper, over the
        // middle, 8 cm from the other; hanging 20 cm below the wrist, the elbows stay about
        // above the grippers.
        let arms = |tool_length_cm| {
            [-45.0, 45.0].map(|x| ArmParams {
                base_cm: [x, 70.0],
                shoulder_height_cm: 40.0,
                reach_cm: 140.0,
                tool_length_cm,
            })
        };
        let (a, b) = ([-13.75, 0.0, 34.68], [16.07, 0.0, 33.46]);
        let elbows_apart = |tool| {
            let [left, right] = arms(tool);
            let (p, q) = (left.pose(a).unwrap(), right.pose(b).unwrap());
            (dist3(p.elbow_cm, q.elbow_cm), arms_cross(&p, &q, 10.0))
        };
        let (bare, bare_cross) = elbows_apart(0.0);
        let (tooled, tooled_cross) = elbows_apart(20.0);
        assert!(bare < 10.0 && bare_cross, "{bare}");
        assert!(tooled > 20.0 && !tooled_cross, "{tooled}");
        // Beyond the gripper: the bare elbow is farther from its base than the gripper is.
        let [left, _] = arms(0.0);
        let pose = left.pose(a).unwrap();
        let from_base = |p: [f64; 3]| (p[0] + 45.0).hypot(p[2] - 70.0);
        assert!(from_base(pose.elbow_cm) > from_base(a));
    }
}
