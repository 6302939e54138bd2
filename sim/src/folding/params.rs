//! The robot's parameters: the arms, the grippers, the motion and the simulation of a fold.

use garment::{Category, PerCategory};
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
    /// How far beyond the mirror image the grippers let go, for each fold of each category's
    /// plan ([`ReleaseOvershoot`]).
    pub release_overshoot: ReleaseOvershoot,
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
    /// [`StepParams::max_extra_substeps`](crate::cloth_world::StepParams::max_extra_substeps).
    pub max_extra_substeps: usize,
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
            release_overshoot: ReleaseOvershoot::default(),
            slip_cm: 1.5,
            settle_speed_cm_per_s: 2.0,
            min_settle_secs: 0.3,
            max_settle_secs: 1.0,
            max_rest_strain: 1.0,
            step_rate_hz: 60.0,
            solver_iterations: 8,
            max_extra_substeps: crate::cloth_world::RAPIER_EXTRA_SUBSTEPS,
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

    /// The grippers' g-fold motion from `starts_cm` over `line`, fold `fold` (in plan order) of
    /// a `category` garment.
    pub fn g_fold(
        &self,
        category: Category,
        fold: usize,
        line: FoldLine,
        starts_cm: Vec<[f64; 3]>,
    ) -> GFold {
        GFold::new(
            line,
            starts_cm,
            self.release_height_cm,
            self.g_fold_slack,
            self.release_overshoot.of(category, fold),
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

/// How far beyond the mirror image the grippers let go, a fraction of each grasp's distance from
/// the fold line (negative: short of it; [`GFold::overshoot`]), for each fold of each category's
/// plan, in plan order (`crate::fold_plan`: a towel's and a pair of pants' two folds, a shirt's
/// three). A scenario gives one number for every fold, or a table of lists by category (a
/// category left out keeps its default).
///
/// A flap of one layer lands short when let go at its mirror image (the cloth is longer than
/// its top view: `crate::g_fold`), and the pants' leg, held at its outer side, lands shorter
/// than most: its unheld hip is laid down before the grippers arrive. A flap that is itself
/// folded, the pants' folded leg carried to the waist, lands beyond its place at the release a
/// single layer needs. README, "Folding", says how each default was chosen.
///
/// [`GFold::overshoot`]: crate::g_fold::GFold::overshoot
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ReleaseOvershootFile")]
pub struct ReleaseOvershoot {
    pub towel: [f64; 2],
    pub pants: [f64; 2],
    pub short_sleeved: [f64; 3],
    pub long_sleeved: [f64; 3],
}

impl Default for ReleaseOvershoot {
    fn default() -> Self {
        Self {
            pants: [PANTS_LEG_RELEASE_OVERSHOOT, PANTS_HEMS_RELEASE_OVERSHOOT],
            ..Self::every_fold(0.05)
        }
    }
}

/// The pants' first fold, the left leg onto the right: a flap of one layer held at its outer
/// side, whose unheld hip lags as it is laid down.
const PANTS_LEG_RELEASE_OVERSHOOT: f64 = 0.10;
/// The pants' second fold, the hems to the waist: the folded leg, two layers.
const PANTS_HEMS_RELEASE_OVERSHOOT: f64 = 0.02;

impl ReleaseOvershoot {
    /// The same fraction for every fold.
    pub fn every_fold(overshoot: f64) -> Self {
        Self {
            towel: [overshoot; 2],
            pants: [overshoot; 2],
            short_sleeved: [overshoot; 3],
            long_sleeved: [overshoot; 3],
        }
    }

    /// The folds' fractions of a `category` garment, in plan order.
    pub fn folds(&self, category: Category) -> &[f64] {
        match category {
            Category::Towel => &self.towel,
            Category::Pants => &self.pants,
            Category::ShortSleeved => &self.short_sleeved,
            Category::LongSleeved => &self.long_sleeved,
        }
    }

    /// The fraction for fold `fold` of a `category` garment; a fold beyond the plan's (none is
    /// planned) takes its last fold's.
    pub fn of(&self, category: Category, fold: usize) -> f64 {
        let folds = self.folds(category);
        folds[fold.min(folds.len() - 1)]
    }
}

/// `release_overshoot` as a scenario writes it: one number, or lists by category.
#[derive(Deserialize)]
#[serde(untagged)]
enum ReleaseOvershootFile {
    EveryFold(f64),
    PerFold(PerFoldFile),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PerFoldFile {
    towel: Option<Vec<f64>>,
    pants: Option<Vec<f64>>,
    short_sleeved: Option<Vec<f64>>,
    long_sleeved: Option<Vec<f64>>,
}

impl TryFrom<ReleaseOvershootFile> for ReleaseOvershoot {
    type Error = String;

    fn try_from(file: ReleaseOvershootFile) -> Result<Self, String> {
        let per_fold = match file {
            ReleaseOvershootFile::EveryFold(overshoot) => return Ok(Self::every_fold(overshoot)),
            ReleaseOvershootFile::PerFold(per_fold) => per_fold,
        };
        fn folds<const N: usize>(
            category: Category,
            given: Option<Vec<f64>>,
            default: [f64; N],
        ) -> Result<[f64; N], String> {
            given.map_or(Ok(default), |values| {
                <[f64; N]>::try_from(values.as_slice()).map_err(|_| {
                    format!(
                        "release_overshoot.{category} has {} values, not one for each of the \
                         plan's {N} folds",
                        values.len()
                    )
                })
            })
        }
        let d = Self::default();
        Ok(Self {
            towel: folds(Category::Towel, per_fold.towel, d.towel)?,
            pants: folds(Category::Pants, per_fold.pants, d.pants)?,
            short_sleeved: folds(
                Category::ShortSleeved,
                per_fold.short_sleeved,
                d.short_sleeved,
            )?,
            long_sleeved: folds(Category::LongSleeved, per_fold.long_sleeved, d.long_sleeved)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fold_plan::plan_folds;
    use crate::template::{NeckCut, Sleeve, pants, shirt, towel};

    #[test]
    fn the_release_overshoot_has_one_fraction_for_each_fold_of_each_plan() {
        let garments = [
            towel(40.0, 60.0),
            pants(36.0, 70.0, 22.0, 16.0, 0.1),
            shirt(
                Category::ShortSleeved,
                40.0,
                56.0,
                Sleeve::straight(8.0, 0.5, 6.0),
                NeckCut::CREW,
            ),
            shirt(
                Category::LongSleeved,
                40.0,
                56.0,
                Sleeve::straight(50.0, 0.5, 6.0),
                NeckCut::CREW,
            ),
        ];
        let overshoot = ReleaseOvershoot::default();
        for t in garments {
            let plan = plan_folds(t.category, &t.landmarks_cm(), 2.0).unwrap();
            assert_eq!(
                overshoot.folds(t.category).len(),
                plan.folds.len(),
                "{}",
                t.category
            );
        }
    }

    #[test]
    fn a_scenario_gives_one_overshoot_for_every_fold_or_lists_by_category() {
        #[derive(Deserialize)]
        struct Robot {
            release_overshoot: ReleaseOvershoot,
        }
        let parse = |text: &str| toml::from_str::<Robot>(text).map(|r| r.release_overshoot);
        let every = parse("release_overshoot = 0.08").unwrap();
        assert_eq!(every, ReleaseOvershoot::every_fold(0.08));
        assert_eq!(every.of(Category::LongSleeved, 2), 0.08);
        let pants_only = parse("release_overshoot = { pants = [0.12, -0.02] }").unwrap();
        let default = ReleaseOvershoot::default();
        assert_eq!(pants_only.pants, [0.12, -0.02]);
        assert_eq!(
            (
                pants_only.towel,
                pants_only.short_sleeved,
                pants_only.long_sleeved
            ),
            (default.towel, default.short_sleeved, default.long_sleeved)
        );
        assert_eq!(pants_only.of(Category::Pants, 0), 0.12);
        assert_eq!(pants_only.of(Category::Pants, 1), -0.02);
        // A list that does not match the plan's folds, or an unknown category, is refused.
        assert!(parse("release_overshoot = { towel = [0.1, 0.1, 0.1] }").is_err());
        assert!(parse("release_overshoot = { socks = [0.1] }").is_err());
    }
}
