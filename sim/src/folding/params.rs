//! The robot's parameters: the arms, the grippers, the motion and the simulation of a fold.

use garment::PerCategory;
use serde::{Deserialize, Serialize};

use crate::arm::ArmParams;
use crate::g_fold::GFold;
use crate::geometry::FoldLine;
use crate::gripper::{GripperKind, TwoFinger};

/// The robot and the folding motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoldingParams {
    /// The left and right arm bases, (X, Z) cm on the table plane (beside the table).
    pub arm_bases_cm: [[f64; 2]; 2],
    pub shoulder_height_cm: f64,
    /// Each arm's reach, cm (the paper's Motoman MA1400: 1.4 m).
    pub reach_cm: f64,
    /// From each wrist down to its gripper's grasp point, cm.
    pub tool_length_cm: f64,
    /// Two arms cross when their links come closer than this, cm.
    pub arm_clearance_cm: f64,
    /// The gripper model (`sim::gripper`): `two_finger` (the default) or `ideal`.
    pub gripper: GripperKind,
    /// The ideal gripper closes on every particle within this top-view distance of its grasp
    /// point, every layer.
    pub grasp_radius_cm: f64,
    /// Two-finger gripper: the finger opening before closing, cm; the cloth within a disc of
    /// this diameter is swept together (a Robotiq 2F-85 opens to 8.5 cm).
    pub finger_opening_cm: f64,
    /// Two-finger gripper: how far below the topmost cloth in its footprint the fingertips
    /// reach on a ridge, cm; deeper layers are not taken there (at an edge every layer is).
    pub pinch_depth_cm: f64,
    /// Two-finger gripper: the relief within its footprint that the fingers gather on cloth
    /// without an edge, cm.
    pub ridge_height_cm: f64,
    /// Two-finger gripper: the fingers' closing force, N (2F-85: 20–235 N; Franka Hand: 70 N).
    pub grip_force_n: f64,
    /// Two-finger gripper: Coulomb friction between a finger pad and the cloth.
    pub pad_friction: f64,
    /// Two-finger gripper: the standard deviation of the grasp's positioning error per table
    /// axis (the camera-to-robot calibration), cm.
    pub positioning_sigma_cm: f64,
    /// Grasp points lie this far inside the garment from their landmark.
    pub grasp_inset_cm: f64,
    /// Mean speed of the farthest gripper along its arc (45 cm/s: an unhurried motion for an
    /// industrial arm, whose tool speeds reach metres per second).
    pub gripper_speed_cm_per_s: f64,
    /// Gripper height above the table at release.
    pub release_height_cm: f64,
    /// The g-fold path's slack at its apex, a fraction of the flap depth ([`GFold::slack`]).
    ///
    /// [`GFold::slack`]: crate::g_fold::GFold::slack
    pub g_fold_slack: f64,
    /// How far beyond the mirror image the grippers let go, a fraction of each grasp's
    /// distance from the fold line; negative lets go short of it ([`GFold::overshoot`]).
    ///
    /// [`GFold::overshoot`]: crate::g_fold::GFold::overshoot
    pub release_overshoot: f64,
    /// A grasped particle farther than this from its place in the gripper has slipped.
    pub slip_cm: f64,
    /// After a release: settled when no particle is faster than this.
    pub settle_speed_cm_per_s: f64,
    pub min_settle_secs: f64,
    /// At most this long after a release the cloth is taken as settled: a flap laid down comes
    /// to rest within it, and only slow creep is left after.
    pub max_settle_secs: f64,
    /// Largest structural edge strain accepted after a fold has settled: beyond it the
    /// simulation is taken as unstable. Crease edges pinned by contact and friction stay
    /// stretched after sound folds; 1.0, an edge at twice its rest length, is beyond any intact
    /// cloth surface and well below an exploding one.
    pub max_rest_strain: f64,
    pub step_rate_hz: f64,
    /// Rapier's solver iterations per step.
    pub solver_iterations: usize,
    /// The folded cloth's particle spacing per category, cm: the garment's spread, simulated on
    /// the data set's mesh (`physics.particle_spacing_cm`), is carried onto a mesh of this
    /// spacing before the fold (`crate::sample::Sample::with_particle_spacing`). A step's cost
    /// grows with the particles, about as the inverse square of the spacing. Towels and
    /// short-sleeved shirts fold on a 2 cm mesh; pants and long-sleeved shirts keep the data
    /// set's 1.25 cm, on which their plans' grasps were made (README, "Folding", says how each
    /// was chosen).
    pub particle_spacing_cm: PerCategory<f64>,
}

impl Default for FoldingParams {
    fn default() -> Self {
        Self {
            arm_bases_cm: [[-45.0, 70.0], [45.0, 70.0]],
            shoulder_height_cm: 40.0,
            reach_cm: 140.0,
            tool_length_cm: 20.0,
            arm_clearance_cm: 10.0,
            gripper: GripperKind::TwoFinger,
            grasp_radius_cm: 2.0,
            finger_opening_cm: 5.0,
            pinch_depth_cm: 1.0,
            ridge_height_cm: 1.0,
            grip_force_n: 20.0,
            pad_friction: 0.5,
            positioning_sigma_cm: 0.5,
            grasp_inset_cm: 2.0,
            gripper_speed_cm_per_s: 45.0,
            release_height_cm: 2.0,
            g_fold_slack: 0.1,
            release_overshoot: 0.05,
            slip_cm: 1.5,
            settle_speed_cm_per_s: 2.0,
            min_settle_secs: 0.3,
            max_settle_secs: 1.0,
            max_rest_strain: 1.0,
            step_rate_hz: 60.0,
            solver_iterations: 8,
            particle_spacing_cm: PerCategory {
                towel: 2.0,
                pants: 1.25,
                short_sleeved: 2.0,
                long_sleeved: 1.25,
            },
        }
    }
}

impl FoldingParams {
    pub fn arms(&self) -> [ArmParams; 2] {
        self.arm_bases_cm.map(|base_cm| ArmParams {
            base_cm,
            shoulder_height_cm: self.shoulder_height_cm,
            reach_cm: self.reach_cm,
            tool_length_cm: self.tool_length_cm,
        })
    }

    /// The grippers' g-fold motion from `starts_cm` over `line`.
    pub fn g_fold(&self, line: FoldLine, starts_cm: Vec<[f64; 3]>) -> GFold {
        GFold::new(
            line,
            starts_cm,
            self.release_height_cm,
            self.g_fold_slack,
            self.release_overshoot,
            self.gripper_speed_cm_per_s,
        )
    }

    /// The two-finger gripper, when it is the model.
    pub fn two_finger(&self) -> Option<TwoFinger> {
        (self.gripper == GripperKind::TwoFinger).then_some(TwoFinger {
            finger_opening_cm: self.finger_opening_cm,
            pinch_depth_cm: self.pinch_depth_cm,
            ridge_height_cm: self.ridge_height_cm,
            grip_force_n: self.grip_force_n,
            pad_friction: self.pad_friction,
        })
    }

    /// The ideal gripper's parameters (the old default behaviour): the same robot with
    /// `gripper = "ideal"`.
    pub fn ideal(self) -> Self {
        Self {
            gripper: GripperKind::Ideal,
            ..self
        }
    }

    /// Where an idle gripper waits: 30 cm in front of its base towards the table centre, 30 cm up.
    pub(super) fn parked_cm(&self, arm: usize) -> [f64; 3] {
        let b = self.arm_bases_cm[arm];
        let len = b[0].hypot(b[1]).max(1e-9);
        let step = 30.0_f64.min(len);
        [b[0] - b[0] / len * step, 30.0, b[1] - b[1] / len * step]
    }
}
