//! Dual-arm folding in the cloth world: a [`FoldPlan`] is checked against the arms (every
//! gripper point of every trajectory within reach, the arms never crossing), then executed fold
//! by fold and pass by pass: each gripper closes on the cloth within `grasp_radius_cm` of its
//! grasp point (every layer there) — when one closes on nothing, the grippers open and the arms
//! take the pass's next feasible option, as a robot that feels an empty gripper would — the
//! grasped particles are attached to a kinematic gripper body (rapier's soft-body attachments),
//! the grippers follow the pass's [`GFold`] trajectory, release, and the cloth settles. A fold
//! is scored as a whole, from before its first pass to after its last.
//!
//! A fold attempt fails, with its cause, when the plan needs a point out of reach or crossing
//! arms, every feasible option of a pass has a gripper closing on no cloth, grasped particles
//! leave a gripper (slip), or the simulation becomes unhealthy. How well a completed fold
//! matches its ideal is scored by the caller ([`crate::fold_score`]) against the ground-truth
//! fold lines.
//!
//! Self-contacts stay on: without them the moved layer passes through the one below.
//!
//! Cost: O(steps · (P + C)) like any cloth simulation; steps ≈ (π d / v + settle) · rate per
//! fold for a flap of depth d carried at speed v.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::arm::{ARM_NAMES, ArmParams, ArmPose, arms_cross};
use crate::cloth_mesh::ClothMesh;
use crate::cloth_world::{ClothWorld, StepParams, Table, vec_from_cm};
use crate::fabric::FabricPhysics;
use crate::fold_plan::{Fold, FoldLine, FoldPlan, Pass};
use crate::g_fold::GFold;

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
    /// A gripper closes on every particle within this top-view distance of its grasp point.
    pub grasp_radius_cm: f64,
    /// Grasp points lie this far inside the garment from their landmark.
    pub grasp_inset_cm: f64,
    /// Mean speed of the farthest gripper along its arc.
    pub gripper_speed_cm_per_s: f64,
    /// Gripper height above the table at release.
    pub release_height_cm: f64,
    /// The g-fold path's slack at its apex, a fraction of the flap depth ([`GFold::slack`]).
    pub g_fold_slack: f64,
    /// A grasped particle farther than this from its place in the gripper has slipped.
    pub slip_cm: f64,
    /// After a release: settled when no particle is faster than this.
    pub settle_speed_cm_per_s: f64,
    pub min_settle_secs: f64,
    pub max_settle_secs: f64,
    /// Largest structural edge strain accepted after a fold has settled: beyond it the
    /// simulation is taken as unstable. Crease edges pinned by contact and friction stay
    /// stretched after sound folds (up to 0.54 measured, on a shirt whose three folds then
    /// scored IoU 0.92–0.96); 1.0, an edge at twice its rest length, is past anything an intact
    /// cloth surface shows and well below an exploding one.
    pub max_rest_strain: f64,
    pub step_rate_hz: f64,
    pub substeps: usize,
}

impl Default for FoldingParams {
    fn default() -> Self {
        Self {
            arm_bases_cm: [[-45.0, 70.0], [45.0, 70.0]],
            shoulder_height_cm: 40.0,
            reach_cm: 140.0,
            tool_length_cm: 20.0,
            arm_clearance_cm: 10.0,
            grasp_radius_cm: 2.0,
            grasp_inset_cm: 2.0,
            gripper_speed_cm_per_s: 30.0,
            release_height_cm: 2.0,
            g_fold_slack: 0.1,
            slip_cm: 1.5,
            settle_speed_cm_per_s: 2.0,
            min_settle_secs: 0.3,
            max_settle_secs: 1.5,
            max_rest_strain: 1.0,
            step_rate_hz: 60.0,
            substeps: 8,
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

    /// Where an idle gripper waits: 30 cm in front of its base towards the table centre, 30 cm up.
    fn parked_cm(&self, arm: usize) -> [f64; 3] {
        let b = self.arm_bases_cm[arm];
        let len = b[0].hypot(b[1]).max(1e-9);
        let step = 30.0_f64.min(len);
        [b[0] - b[0] / len * step, 30.0, b[1] - b[1] / len * step]
    }
}

/// Why a fold attempt stopped. `fold` is the fold's index in the plan, from 0; the messages
/// number folds from 1, as the recording's log does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FoldFailure {
    #[error("fold {}: {reason}", .fold + 1)]
    Unreachable { fold: usize, reason: String },
    #[error("fold {}: the arms would cross (links closer than {clearance_cm} cm)", .fold + 1)]
    ArmsCross { fold: usize, clearance_cm: f64 },
    #[error(
        "fold {}: gripper {gripper} found no cloth within {radius_cm} cm of its grasp point",
        .fold + 1
    )]
    GraspMissed {
        fold: usize,
        gripper: usize,
        radius_cm: f64,
    },
    #[error(
        "fold {}: {particles} grasped particles left gripper {gripper} (up to {distance_cm:.1} cm)",
        .fold + 1
    )]
    GraspSlip {
        fold: usize,
        gripper: usize,
        particles: usize,
        distance_cm: f64,
    },
    #[error("fold {}: the simulation became unhealthy: {reason}", .fold + 1)]
    Physics { fold: usize, reason: String },
}

/// One gripper during a fold.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    pub arm: usize,
    pub grasped: Vec<u32>,
}

/// What the simulation shows at one step.
#[derive(Debug)]
pub struct FoldFrame<'a> {
    pub time_secs: f64,
    pub step: usize,
    pub fold: usize,
    pub positions_cm: &'a [[f64; 3]],
    /// Both arms' joints, left then right.
    pub arms: [ArmPose; 2],
    /// The particles each arm holds (empty when open).
    pub grasped: [&'a [u32]; 2],
}

/// Watches an execution (the recording, a progress bar); every method has a no-op default.
pub trait FoldObserver {
    /// A fold begins: its motion, and which arm drives each of its grippers.
    fn fold_started(&mut self, _time_secs: f64, _fold: usize, _motion: &GFold, _arms: &[usize]) {}
    fn frame(&mut self, _frame: &FoldFrame<'_>) {}
    fn event(&mut self, _time_secs: f64, _text: &str) {}
}

/// An observer that watches nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl FoldObserver for NoObserver {}

/// One completed fold.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecutedFold {
    /// The grasp points used (one of the options of each pass, in order).
    pub grasps_cm: Vec<[f64; 2]>,
    /// The grippers of every pass, in order.
    pub grippers: Vec<Gripper>,
    /// The cloth before the first pass and after the last.
    pub before_cm: Vec<[f64; 3]>,
    pub after_cm: Vec<[f64; 3]>,
    /// The largest distance of a grasped particle from its place in the gripper, cm.
    pub max_slip_cm: f64,
    pub steps: usize,
}

/// The result of executing a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    pub folds: Vec<ExecutedFold>,
    pub failure: Option<FoldFailure>,
    pub steps: usize,
    pub sim_secs: f64,
    pub final_cm: Vec<[f64; 3]>,
}

/// How one fold is carried out: the grasp points chosen among the fold's options and the arm
/// driving each.
#[derive(Debug, Clone, PartialEq)]
pub struct Grasping {
    pub grasps_cm: Vec<[f64; 2]>,
    pub arms: Vec<usize>,
}

/// For each pass of each fold, every grasp option (in the plan's order of preference) with an
/// arm assignment that keeps every trajectory point within reach and the arms from crossing, at
/// least one; or why the pass has none (its first option's failure). With two grasps both
/// assignments are tried, with one both arms (the idle one parked).
pub fn assign_arms(
    plan: &FoldPlan,
    params: &FoldingParams,
) -> Result<Vec<Vec<Vec<Grasping>>>, FoldFailure> {
    plan.folds
        .iter()
        .enumerate()
        .map(|(k, fold)| {
            fold.passes
                .iter()
                .map(|pass| assign_pass(k, fold.line, pass, params))
                .collect()
        })
        .collect()
}

fn assign_pass(
    k: usize,
    line: FoldLine,
    pass: &Pass,
    params: &FoldingParams,
) -> Result<Vec<Grasping>, FoldFailure> {
    let mut first_failure = None;
    let mut feasible = Vec::new();
    for grasps in &pass.grasp_options_cm {
        match assign_option(k, line, grasps, params) {
            Ok(arms) => feasible.push(Grasping {
                grasps_cm: grasps.clone(),
                arms,
            }),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    if feasible.is_empty() {
        return Err(first_failure.unwrap_or(FoldFailure::Unreachable {
            fold: k,
            reason: "the fold has no grasp points".to_string(),
        }));
    }
    Ok(feasible)
}

/// The arms for one set of grasp points of fold `k`.
fn assign_option(
    k: usize,
    line: FoldLine,
    grasps_cm: &[[f64; 2]],
    params: &FoldingParams,
) -> Result<Vec<usize>, FoldFailure> {
    const SAMPLES: usize = 48;
    let arms = params.arms();
    let starts: Vec<[f64; 3]> = grasps_cm.iter().map(|g| [g[0], 0.0, g[1]]).collect();
    let motion = GFold::new(
        line,
        starts,
        params.release_height_cm,
        params.g_fold_slack,
        params.gripper_speed_cm_per_s,
    );
    let candidates: Vec<Vec<usize>> = match grasps_cm.len() {
        1 => vec![vec![0], vec![1]],
        2 => vec![vec![0, 1], vec![1, 0]],
        n => {
            return Err(FoldFailure::Unreachable {
                fold: k,
                reason: format!("{n} grasp points for two arms"),
            });
        }
    };
    let check = |assignment: &[usize]| -> Result<(), FoldFailure> {
        for i in 0..=SAMPLES {
            let t = motion.duration_secs * i as f64 / SAMPLES as f64;
            let mut targets = [params.parked_cm(0), params.parked_cm(1)];
            for (g, &arm) in assignment.iter().enumerate() {
                targets[arm] = motion.position_cm(g, t);
            }
            let pose = |arm: usize| {
                arms[arm]
                    .pose(targets[arm])
                    .map_err(|e| FoldFailure::Unreachable {
                        fold: k,
                        reason: format!("{} arm: {e}", ARM_NAMES[arm]),
                    })
            };
            let (left, right) = (pose(0)?, pose(1)?);
            if arms_cross(&left, &right, params.arm_clearance_cm) {
                return Err(FoldFailure::ArmsCross {
                    fold: k,
                    clearance_cm: params.arm_clearance_cm,
                });
            }
        }
        Ok(())
    };
    let mut first_failure = None;
    for candidate in candidates {
        match check(&candidate) {
            Ok(()) => return Ok(candidate),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    Err(first_failure.expect("at least one candidate"))
}

/// Executes `plan` on the cloth of `mesh` lying at `start_cm`.
pub fn execute(
    mesh: &ClothMesh,
    fabric: &FabricPhysics,
    table: Table,
    start_cm: &[[f64; 3]],
    plan: &FoldPlan,
    params: &FoldingParams,
    observer: &mut dyn FoldObserver,
) -> Execution {
    let mut execution = Execution {
        folds: Vec::new(),
        failure: None,
        steps: 0,
        sim_secs: 0.0,
        final_cm: start_cm.to_vec(),
    };
    let assignments = match assign_arms(plan, params) {
        Ok(a) => a,
        Err(e) => {
            observer.event(0.0, &format!("plan rejected: {e}"));
            execution.failure = Some(e);
            return execution;
        }
    };
    let mut world = ClothWorld::new(
        mesh,
        fabric,
        table,
        StepParams {
            rate_hz: params.step_rate_hz,
            substeps: params.substeps,
            self_contacts: true,
        },
        start_cm,
    );
    let mut sim = Simulation {
        grippers: [0, 1].map(|arm| {
            world.world.insert_body(
                RigidBodyBuilder::kinematic_position_based()
                    .translation(vec_from_cm(params.parked_cm(arm))),
            )
        }),
        world,
        params,
        gripper_cm: [0, 1].map(|arm| params.parked_cm(arm)),
        held: [Vec::new(), Vec::new()],
    };
    for (k, (fold, passes)) in plan.folds.iter().zip(&assignments).enumerate() {
        match sim.fold(k, fold, passes, observer) {
            Ok(done) => execution.folds.push(done),
            Err(e) => {
                observer.event(sim.time_secs(), &format!("failed: {e}"));
                execution.failure = Some(e);
                break;
            }
        }
    }
    execution.steps = sim.world.steps();
    execution.sim_secs = sim.time_secs();
    execution.final_cm = sim.world.positions_cm();
    execution
}

/// The world with its two gripper bodies.
struct Simulation<'p> {
    world: ClothWorld,
    grippers: [RigidBodyHandle; 2],
    params: &'p FoldingParams,
    gripper_cm: [[f64; 3]; 2],
    /// Per arm: (particle, its offset from the gripper at the grasp, cm).
    held: [Vec<(u32, [f64; 3])>; 2],
}

impl Simulation<'_> {
    fn time_secs(&self) -> f64 {
        self.world.steps() as f64 * self.world.dt_secs()
    }

    /// Moves the grippers to `targets` over the next step and steps.
    fn step(
        &mut self,
        k: usize,
        targets: [[f64; 3]; 2],
        observer: &mut dyn FoldObserver,
    ) -> Result<(), FoldFailure> {
        for arm in 0..2 {
            self.world.world.bodies[self.grippers[arm]]
                .set_next_kinematic_translation(vec_from_cm(targets[arm]));
        }
        if self.held.iter().any(|h| !h.is_empty()) {
            self.world.world.soft_bodies[self.world.cloth].wake_up();
        }
        self.world.step().map_err(|e| FoldFailure::Physics {
            fold: k,
            reason: e.to_string(),
        })?;
        self.gripper_cm = targets;
        let arms = self.params.arms();
        let poses = [0, 1].map(|arm| arms[arm].pose(targets[arm]));
        let poses = match poses {
            [Ok(a), Ok(b)] => [a, b],
            [Err(e), _] | [_, Err(e)] => {
                return Err(FoldFailure::Unreachable {
                    fold: k,
                    reason: e.to_string(),
                });
            }
        };
        let held: [Vec<u32>; 2] = [0, 1].map(|arm| self.held[arm].iter().map(|h| h.0).collect());
        let positions = self.world.positions_cm();
        observer.frame(&FoldFrame {
            time_secs: self.time_secs(),
            step: self.world.steps(),
            fold: k,
            positions_cm: &positions,
            arms: poses,
            grasped: [&held[0], &held[1]],
        });
        Ok(())
    }

    /// Fold `k`, each of its passes carried out with the first of its feasible graspings whose
    /// grippers all close on cloth.
    fn fold(
        &mut self,
        k: usize,
        fold: &Fold,
        passes: &[Vec<Grasping>],
        observer: &mut dyn FoldObserver,
    ) -> Result<ExecutedFold, FoldFailure> {
        let start_steps = self.world.steps();
        let before_cm = self.world.positions_cm();
        let mut all_grippers = Vec::new();
        let mut max_slip_cm: f64 = 0.0;
        let mut grasps_cm = Vec::new();
        for (p, graspings) in passes.iter().enumerate() {
            let name = if passes.len() == 1 {
                fold.name.clone()
            } else {
                format!("{}, pass {} of {}", fold.name, p + 1, passes.len())
            };
            let positions = self.world.positions_cm();
            let (grasping, grippers) = self.close_grippers(k, &positions, graspings, observer)?;
            let slip_cm = self.pass(
                k, fold.line, &name, &positions, grasping, &grippers, observer,
            )?;
            grasps_cm.extend(&grasping.grasps_cm);
            all_grippers.extend(grippers);
            max_slip_cm = max_slip_cm.max(slip_cm);
        }
        Ok(ExecutedFold {
            grasps_cm,
            grippers: all_grippers,
            before_cm,
            after_cm: self.world.positions_cm(),
            max_slip_cm,
            steps: self.world.steps() - start_steps,
        })
    }

    /// The first of `graspings` whose every gripper finds cloth (the particles at `positions`)
    /// within the grasp radius of its point (in the top view, every layer), with the particles
    /// each grasps; an option with an empty gripper is logged and passed over. When every option
    /// has one, the first option's empty gripper is the failure.
    fn close_grippers<'g>(
        &self,
        k: usize,
        positions: &[[f64; 3]],
        graspings: &'g [Grasping],
        observer: &mut dyn FoldObserver,
    ) -> Result<(&'g Grasping, Vec<Gripper>), FoldFailure> {
        let r = self.params.grasp_radius_cm;
        let mut first_miss = None;
        for (o, grasping) in graspings.iter().enumerate() {
            let grippers: Vec<Gripper> = grasping
                .grasps_cm
                .iter()
                .zip(&grasping.arms)
                .map(|(point, &arm)| Gripper {
                    arm,
                    grasped: (0..positions.len() as u32)
                        .filter(|&i| {
                            let p = positions[i as usize];
                            (p[0] - point[0]).hypot(p[2] - point[1]) <= r
                        })
                        .collect(),
                })
                .collect();
            match grippers.iter().position(|g| g.grasped.is_empty()) {
                None => return Ok((grasping, grippers)),
                Some(gripper) => {
                    let miss = FoldFailure::GraspMissed {
                        fold: k,
                        gripper,
                        radius_cm: r,
                    };
                    observer.event(
                        self.time_secs(),
                        &format!(
                            "{miss}; grasp option {} of {} passed over",
                            o + 1,
                            graspings.len()
                        ),
                    );
                    first_miss.get_or_insert(miss);
                }
            }
        }
        Err(first_miss.unwrap_or(FoldFailure::Unreachable {
            fold: k,
            reason: "the pass has no grasp points".to_string(),
        }))
    }

    /// One pass of fold `k` over `line` with `grippers` closed on the cloth (at `before`) at
    /// the points of `grasping`: carry, release, settle. The largest slip.
    fn pass(
        &mut self,
        k: usize,
        line: FoldLine,
        name: &str,
        before: &[[f64; 3]],
        grasping: &Grasping,
        grippers: &[Gripper],
        observer: &mut dyn FoldObserver,
    ) -> Result<f64, FoldFailure> {
        let arms = &grasping.arms[..];
        // Each gripper closes on the top of the cloth at its grasp point.
        let starts: Vec<[f64; 3]> = grasping
            .grasps_cm
            .iter()
            .zip(grippers)
            .map(|(point, gripper)| {
                let top = gripper
                    .grasped
                    .iter()
                    .map(|&i| before[i as usize][1])
                    .fold(f64::NEG_INFINITY, f64::max);
                [point[0], top, point[1]]
            })
            .collect();
        let motion = GFold::new(
            line,
            starts.clone(),
            self.params.release_height_cm,
            self.params.g_fold_slack,
            self.params.gripper_speed_cm_per_s,
        );
        // The grippers reach their grasp points (the cloth does not move meanwhile).
        let mut targets = self.gripper_cm;
        for (g, gripper) in grippers.iter().enumerate() {
            targets[gripper.arm] = starts[g];
            self.world.world.bodies[self.grippers[gripper.arm]]
                .set_translation(vec_from_cm(starts[g]), true);
        }
        self.gripper_cm = targets;
        for (g, gripper) in grippers.iter().enumerate() {
            let body = self.grippers[gripper.arm];
            let soft = &mut self.world.world.soft_bodies[self.world.cloth];
            for &i in &gripper.grasped {
                soft.attach_particle(i as usize, body, &self.world.world.bodies);
                let p = before[i as usize];
                self.held[gripper.arm].push((
                    i,
                    [
                        p[0] - starts[g][0],
                        p[1] - starts[g][1],
                        p[2] - starts[g][2],
                    ],
                ));
            }
        }
        observer.fold_started(self.time_secs(), k, &motion, arms);
        observer.event(
            self.time_secs(),
            &format!(
                "fold {}: {name}; grasped {} particles",
                k + 1,
                grippers
                    .iter()
                    .map(|g| format!("{} ({} arm)", g.grasped.len(), ARM_NAMES[g.arm]))
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        );
        let dt = self.world.dt_secs();
        let steps = (motion.duration_secs / dt).ceil() as usize;
        for s in 1..=steps {
            let t = s as f64 * dt;
            for (g, gripper) in grippers.iter().enumerate() {
                targets[gripper.arm] = motion.position_cm(g, t);
            }
            self.step(k, targets, observer)?;
        }
        // Slip: a grasped particle away from its place in the gripper.
        let positions = self.world.positions_cm();
        let mut max_slip_cm: f64 = 0.0;
        for gripper in grippers {
            let at = self.gripper_cm[gripper.arm];
            let mut slipped = 0;
            let mut worst: f64 = 0.0;
            for &(i, offset) in &self.held[gripper.arm] {
                let p = positions[i as usize];
                let d = (0..3)
                    .map(|c| (p[c] - at[c] - offset[c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                worst = worst.max(d);
                slipped += usize::from(d > self.params.slip_cm);
            }
            max_slip_cm = max_slip_cm.max(worst);
            if slipped > 0 {
                return Err(FoldFailure::GraspSlip {
                    fold: k,
                    gripper: gripper.arm,
                    particles: slipped,
                    distance_cm: worst,
                });
            }
        }
        // Release and lift the grippers away, then let the cloth settle.
        for gripper in grippers {
            let soft = &mut self.world.world.soft_bodies[self.world.cloth];
            for &(i, _) in &self.held[gripper.arm] {
                soft.detach_particle(i as usize);
            }
            self.held[gripper.arm].clear();
        }
        observer.event(self.time_secs(), &format!("fold {}: released", k + 1));
        let release = self.gripper_cm;
        let min_steps = (self.params.min_settle_secs / dt).ceil() as usize;
        let max_steps = (self.params.max_settle_secs / dt).ceil() as usize;
        for s in 1..=max_steps {
            let lift = (s as f64 / min_steps.max(1) as f64).min(1.0);
            let targets = [0, 1].map(|arm| {
                let parked = self.params.parked_cm(arm);
                let from = release[arm];
                std::array::from_fn(|c| from[c] + lift * (parked[c] - from[c]))
            });
            self.step(k, targets, observer)?;
            if s >= min_steps
                && (self.world.is_sleeping()
                    || self.world.max_speed_cm_per_s() < self.params.settle_speed_cm_per_s)
            {
                break;
            }
        }
        self.world
            .check_rest_state(self.params.max_rest_strain)
            .map_err(|e| FoldFailure::Physics {
                fold: k,
                reason: e.to_string(),
            })?;
        observer.event(self.time_secs(), &format!("fold {}: settled", k + 1));
        Ok(max_slip_cm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric::FabricPreset;
    use crate::fold_plan::plan_folds;
    use crate::fold_score::{ideal_fold_cm, moved_on_top_fraction, silhouette_iou, top_view_cm};
    use crate::template::{Placement, towel};
    use garment::Category;

    /// A terry towel of `width_cm` × `length_cm` with particles `spacing_cm` apart lying flat,
    /// turned and moved a little: its mesh, particles and landmarks.
    fn flat_towel(
        width_cm: f64,
        length_cm: f64,
        spacing_cm: f64,
    ) -> (ClothMesh, Vec<[f64; 3]>, Vec<[f64; 2]>) {
        let template = towel(width_cm, length_cm);
        let mesh = ClothMesh::from_template(&template, spacing_cm).unwrap();
        let placement = Placement {
            rotation_rad: 0.4,
            offset_cm: [3.0, -5.0],
        };
        let thickness = FabricPreset::Terry.physics().thickness_cm;
        let positions = mesh.flat_positions_cm(&placement, thickness / 2.0);
        let landmarks = template
            .landmarks_cm()
            .into_iter()
            .map(|p| placement.apply(p))
            .collect();
        (mesh, positions, landmarks)
    }

    #[test]
    fn a_towel_folded_in_half_from_true_landmarks_matches_the_ideal_with_the_moved_half_on_top() {
        let (mesh, start, landmarks) = flat_towel(30.0, 45.0, 1.25);
        let params = FoldingParams::default();
        let mut plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        plan.folds.truncate(1);
        let fabric = FabricPreset::Terry.physics();
        let run = execute(
            &mesh,
            &fabric,
            Table::default(),
            &start,
            &plan,
            &params,
            &mut NoObserver,
        );
        assert_eq!(run.failure, None);
        let fold = &run.folds[0];
        let line = &plan.folds[0].line;
        let ideal = ideal_fold_cm(&fold.before_cm, line);
        let iou = silhouette_iou(&mesh.triangles, &top_view_cm(&fold.after_cm), &ideal, 0.5);
        assert!(iou >= 0.9, "IoU {iou}");
        let moved: Vec<bool> = fold
            .before_cm
            .iter()
            .map(|p| line.signed_distance_cm([p[0], p[2]]) > 0.0)
            .collect();
        let on_top = moved_on_top_fraction(&fold.after_cm, &moved, 1.0).unwrap();
        assert!(on_top >= 0.95, "{on_top}");
    }

    #[test]
    fn a_grasp_beyond_the_arms_reach_fails_the_plan_as_unreachable() {
        let (mesh, start, landmarks) = flat_towel(30.0, 45.0, 1.25);
        let params = FoldingParams {
            arm_bases_cm: [[-20.0, 120.0], [20.0, 120.0]],
            reach_cm: 100.0,
            ..FoldingParams::default()
        };
        let plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        let run = execute(
            &mesh,
            &FabricPreset::Terry.physics(),
            Table::default(),
            &start,
            &plan,
            &params,
            &mut NoObserver,
        );
        assert!(
            matches!(run.failure, Some(FoldFailure::Unreachable { fold: 0, .. })),
            "{:?}",
            run.failure
        );
        assert!(run.folds.is_empty() && run.steps == 0);
        // Within reach, the same plan is accepted.
        let accepted = assign_arms(&plan, &FoldingParams::default());
        assert!(accepted.is_ok(), "{accepted:?}");
    }

    #[test]
    fn an_option_whose_gripper_closes_on_no_cloth_is_passed_over_for_the_next() {
        let (mesh, start, landmarks) = flat_towel(16.0, 24.0, 2.0);
        let fabric = FabricPreset::Terry.physics();
        let params = FoldingParams::default();
        let mut plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        plan.folds.truncate(1);
        let run = |plan: &FoldPlan| {
            execute(
                &mesh,
                &fabric,
                Table::default(),
                &start,
                plan,
                &params,
                &mut NoObserver,
            )
        };
        let plain = run(&plan);
        assert_eq!(plain.failure, None);
        // A first option with one point 5 cm beyond the towel's corner (out along the diagonal
        // from the centre through the grasp point, which lies the inset inside the corner).
        let options = &plan.folds[0].passes[0].grasp_options_cm;
        let [a, b] = [options[0][0], options[0][1]];
        let centre = [0, 1].map(|c| landmarks.iter().map(|p| p[c]).sum::<f64>() / 4.0);
        let out = [a[0] - centre[0], a[1] - centre[1]];
        let scale = (params.grasp_inset_cm + 5.0) / out[0].hypot(out[1]);
        let off = [a[0] + out[0] * scale, a[1] + out[1] * scale];
        assert!(
            start
                .iter()
                .all(|p| (p[0] - off[0]).hypot(p[2] - off[1]) > 4.0)
        );
        let mut missing = plan.clone();
        missing.folds[0].passes[0]
            .grasp_options_cm
            .insert(0, vec![off, b]);
        // The arms can carry it out, so only the empty gripper rules it out.
        let feasible = assign_arms(&missing, &params).unwrap();
        assert_eq!(feasible[0][0][0].grasps_cm, vec![off, b]);
        // Passed over without moving the cloth: the same fold as without it, bit for bit.
        let passed = run(&missing);
        assert_eq!(passed.failure, None);
        assert_eq!(passed.folds[0].grasps_cm, plain.folds[0].grasps_cm);
        assert_eq!(passed.steps, plain.steps);
        assert_eq!(passed.final_cm, plain.final_cm);
        // With no other option the fold fails there, before any step.
        missing.folds[0].passes[0].grasp_options_cm.truncate(1);
        let failed = run(&missing);
        assert_eq!(
            failed.failure,
            Some(FoldFailure::GraspMissed {
                fold: 0,
                gripper: 0,
                radius_cm: params.grasp_radius_cm
            })
        );
        assert!(failed.folds.is_empty() && failed.steps == 0);
    }

    #[test]
    fn an_execution_depends_only_on_its_inputs() {
        // The same plan on the same cloth, twice (once on another thread): the same particles
        // at the end, bit for bit, after the same number of steps.
        let (mesh, start, landmarks) = flat_towel(16.0, 24.0, 2.0);
        let fabric = FabricPreset::Terry.physics();
        let params = FoldingParams::default();
        let plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        let run = || {
            execute(
                &mesh,
                &fabric,
                Table::default(),
                &start,
                &plan,
                &params,
                &mut NoObserver,
            )
        };
        let here = run();
        let there = std::thread::scope(|s| s.spawn(run).join().unwrap());
        assert_eq!(here.failure, None);
        assert_eq!(here.folds.len(), 2);
        assert_eq!(here.steps, there.steps);
        assert_eq!(here.final_cm, there.final_cm);
    }
}
