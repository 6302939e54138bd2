//! Executing a plan in the cloth world: the grippers are kinematic bodies of a [`ClothWorld`];
//! fold by fold and pass by pass, each gripper closes on the cloth within `grasp_radius_cm` of
//! its grasp point (every layer there), and when one closes on nothing the grippers open and the
//! arms take the pass's next feasible option, as a robot that feels an empty gripper does. The
//! grasped particles are attached to their gripper (rapier's soft-body attachments), the grippers
//! follow the pass's [`GFold`] trajectory, release and park, and the cloth settles. Every step is
//! reported to the [`FoldObserver`].
//!
//! Self-contacts stay on: without them the moved layer passes through the one below.
//!
//! Cost: O(steps · (P + C)) for P particles and C contact candidates; a pass takes about
//! rate · (2√2 d / v + settle) steps for a flap of depth d carried at mean speed v.

use rapier3d::prelude::RigidBodyHandle;

use crate::arm::ARM_NAMES;
use crate::cloth_mesh::ClothMesh;
use crate::cloth_world::{ClothWorld, StepParams, Table};
use crate::fabric::FabricPhysics;
use crate::fold_plan::{Fold, FoldLine, FoldPlan};
use crate::g_fold::GFold;
use crate::geometry::{dist, top_view};

use super::arm_assignment::{FeasiblePasses, Grasping, PassOptions, assign_arms};
use super::failure::FoldFailure;
use super::observer::{FoldFrame, FoldObserver};
use super::params::FoldingParams;

/// One gripper during a fold.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    pub arm: usize,
    pub grasped: Vec<u32>,
}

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
            solver_iterations: params.solver_iterations,
            self_contacts: true,
        },
        start_cm,
    );
    let mut sim = Simulation {
        grippers: [0, 1].map(|arm| world.insert_kinematic_body(params.parked_cm(arm))),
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
    /// The particles each arm holds.
    held: [Vec<HeldParticle>; 2],
}

/// A particle in a gripper, with its offset from the gripper at the grasp, cm.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeldParticle {
    particle: u32,
    offset_cm: [f64; 3],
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
            self.world
                .set_next_kinematic_translation(self.grippers[arm], targets[arm]);
        }
        if self.held.iter().any(|h| !h.is_empty()) {
            self.world.wake_cloth();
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
        let held: [Vec<u32>; 2] =
            [0, 1].map(|arm| self.held[arm].iter().map(|h| h.particle).collect());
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
        passes: &FeasiblePasses,
        observer: &mut dyn FoldObserver,
    ) -> Result<ExecutedFold, FoldFailure> {
        let start_steps = self.world.steps();
        let before_cm = self.world.positions_cm();
        let mut all_grippers = Vec::new();
        let mut max_slip_cm: f64 = 0.0;
        let mut grasps_cm = Vec::new();
        let count = passes.passes.len();
        for (p, options) in passes.passes.iter().enumerate() {
            let name = if count == 1 {
                fold.name.clone()
            } else {
                format!("{}, pass {} of {}", fold.name, p + 1, count)
            };
            let positions = self.world.positions_cm();
            let (grasping, grippers) = self.close_grippers(k, &positions, options, observer)?;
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

    /// The first of `options` whose every gripper finds cloth (the particles at `positions`)
    /// within the grasp radius of its point (in the top view, every layer), with the particles
    /// each grasps; an option with an empty gripper is logged and passed over. When every option
    /// has one, the first option's empty gripper is the failure.
    fn close_grippers<'g>(
        &self,
        k: usize,
        positions: &[[f64; 3]],
        options: &'g PassOptions,
        observer: &mut dyn FoldObserver,
    ) -> Result<(&'g Grasping, Vec<Gripper>), FoldFailure> {
        let r = self.params.grasp_radius_cm;
        let mut first_miss = None;
        for (o, grasping) in options.options.iter().enumerate() {
            let grippers: Vec<Gripper> = grasping
                .grasps_cm
                .iter()
                .zip(&grasping.arms)
                .map(|(point, &arm)| Gripper {
                    arm,
                    grasped: (0..positions.len() as u32)
                        .filter(|&i| dist(top_view(positions[i as usize]), *point) <= r)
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
                            options.options.len()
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
            self.world
                .set_body_translation(self.grippers[gripper.arm], starts[g]);
        }
        self.gripper_cm = targets;
        for (g, gripper) in grippers.iter().enumerate() {
            let body = self.grippers[gripper.arm];
            for &i in &gripper.grasped {
                self.world.attach_particle(i as usize, body);
                let p = before[i as usize];
                self.held[gripper.arm].push(HeldParticle {
                    particle: i,
                    offset_cm: [
                        p[0] - starts[g][0],
                        p[1] - starts[g][1],
                        p[2] - starts[g][2],
                    ],
                });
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
            for held in &self.held[gripper.arm] {
                let p = positions[held.particle as usize];
                let d = (0..3)
                    .map(|c| (p[c] - at[c] - held.offset_cm[c]).powi(2))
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
            for h in &self.held[gripper.arm] {
                self.world.detach_particle(h.particle as usize);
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
    use crate::folding::NoObserver;
    use crate::folding::fixtures::flat_towel;
    use garment::Category;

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
        assert_eq!(feasible[0].passes[0].options[0].grasps_cm, vec![off, b]);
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
