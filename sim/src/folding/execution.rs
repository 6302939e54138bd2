//! Executing a plan in the cloth world: the grippers are kinematic bodies of a [`ClothWorld`];
//! fold by fold and pass by pass, each gripper closes on the cloth at its grasp point as its
//! model decides ([`crate::gripper`]: the ideal gripper takes every particle within
//! `grasp_radius_cm`, every layer; the two-finger gripper lands off by its positioning error and
//! takes every layer at an edge and the top at a ridge), and when one closes on nothing the
//! grippers open and the arms take the pass's next feasible option, as a robot that feels an
//! empty gripper does. When every option of a pass after a fold's first closes on nothing,
//! the pass is left out: what it would carry has come along with an earlier pass (the fold is
//! scored as it lies); in a fold's first pass that is the attempt's failure. The grasped
//! particles are attached to their gripper (rapier's soft-body attachments), the grippers follow the pass's [`GFold`](crate::g_fold::GFold) trajectory
//! (shifted by their positioning errors: the arm carries out the planned motion in its own,
//! miscalibrated frame), turning with the flap as it prescribes, release and park, and the cloth
//! settles. The two-finger gripper lets go of a particle pulled harder than its share of the
//! grip's friction bound, each step. Every step, grasp and event is reported to the
//! [`FoldObserver`], and every grasp kept as a [`GraspRecord`].
//!
//! Self-contacts stay on: without them the moved layer passes through the one below.
//!
//! Cost: O(steps · (P + C)) for P particles and C contact candidates; a pass takes about
//! rate · (2√2 d / v + settle) steps for a flap of depth d carried at mean speed v.

use garment::Category;
use rapier3d::prelude::RigidBodyHandle;

use crate::arm::ARM_NAMES;
use crate::cloth_mesh::ClothMesh;
use crate::cloth_world::{ClothWorld, StepParams, Table, Turn};
use crate::fabric::FabricPhysics;
use crate::fold_plan::{Fold, FoldLine, FoldPlan};
use crate::geometry::{dist, top_view};
use crate::gripper::{ClothSpring, GraspIndex, TwoFinger, positioning_error_cm};

use super::arm_assignment::{FeasiblePasses, Grasping, PassOptions, assign_arms, assign_fold};
use super::failure::FoldFailure;
use super::grasp_record::{GraspOutcome, GraspRecord};
use super::observer::{FoldFrame, FoldObserver};
use super::params::FoldingParams;
use super::supervisor::{FoldSupervisor, SettledFold, Supervision};

/// One gripper during a fold.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    pub arm: usize,
    pub grasped: Vec<u32>,
}

/// One completed fold.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecutedFold {
    /// The fold as carried out: its first try's name and line (the plan's, or as the
    /// supervisor revised it).
    pub name: String,
    pub line: FoldLine,
    /// How many times its passes were carried out: 1, and one more for each retry.
    pub tries: usize,
    /// The grasp points used (one of the options of each pass, in order, retries included).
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
    /// Every grasp, in order, with its outcome (also those of a failed fold).
    pub grasps: Vec<GraspRecord>,
    /// Whether the plan ran as it was given: no retry carried out and no revision taken. A
    /// supervisor that only watched leaves the execution the same as [`super::OpenLoop`]'s, step
    /// for step (the simulation is deterministic, and looking does not touch it).
    pub followed_plan: bool,
}

/// Executes `plan` on the cloth of `mesh` lying at `start_cm`; `seed` draws the grippers'
/// positioning errors. After each fold `supervisor` says what comes next ([`Supervision`]).
#[allow(clippy::too_many_arguments)]
pub fn execute(
    mesh: &ClothMesh,
    fabric: &FabricPhysics,
    table: Table,
    start_cm: &[[f64; 3]],
    plan: &FoldPlan,
    params: &FoldingParams,
    seed: u64,
    observer: &mut dyn FoldObserver,
    supervisor: &mut dyn FoldSupervisor,
) -> Execution {
    let mut execution = Execution {
        folds: Vec::new(),
        failure: None,
        steps: 0,
        sim_secs: 0.0,
        final_cm: start_cm.to_vec(),
        grasps: Vec::new(),
        followed_plan: true,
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
            max_extra_substeps: params.max_extra_substeps,
            self_contacts: true,
        },
        start_cm,
    );
    let two_finger = params.two_finger().map(|gripper| Hold {
        gripper,
        springs: world.structural_springs(),
        masses_kg: world.particle_masses_kg(),
        stretch_hz: fabric.stretch_hz,
    });
    let mut sim = Simulation {
        category: plan.category,
        grippers: [0, 1].map(|arm| world.insert_kinematic_body(params.parked_cm(arm))),
        world,
        params,
        triangles: &mesh.triangles,
        seed,
        two_finger,
        gripper_cm: [0, 1].map(|arm| params.parked_cm(arm)),
        held: [Vec::new(), Vec::new()],
        grasps: Vec::new(),
        active: [None, None],
        followed_plan: true,
    };
    let mut folds = plan.folds.clone();
    let mut assignments = assignments;
    let mut k = 0;
    while k < folds.len() {
        match sim.supervised_fold(k, &mut folds, &mut assignments, supervisor, observer) {
            Ok(done) => execution.folds.push(done),
            Err(e) => {
                observer.event(sim.time_secs(), &format!("failed: {e}"));
                execution.failure = Some(e);
                break;
            }
        }
        k += 1;
    }
    execution.steps = sim.world.steps();
    execution.sim_secs = sim.time_secs();
    execution.final_cm = sim.world.positions_cm();
    execution.grasps = sim.grasps;
    execution.followed_plan = sim.followed_plan;
    execution
}

/// The most times one fold's passes are carried out, retries included, whatever a supervisor
/// asks.
pub const MAX_TRIES: usize = 4;

/// The world with its two gripper bodies.
struct Simulation<'p> {
    /// The garment's category, whose plan is carried out.
    category: Category,
    world: ClothWorld,
    grippers: [RigidBodyHandle; 2],
    params: &'p FoldingParams,
    triangles: &'p [[u32; 3]],
    seed: u64,
    /// The two-finger gripper and what its hold needs (none: the ideal gripper).
    two_finger: Option<Hold>,
    gripper_cm: [[f64; 3]; 2],
    /// The particles each arm holds.
    held: [Vec<HeldParticle>; 2],
    grasps: Vec<GraspRecord>,
    /// The record of each arm's current grasp, while it holds.
    active: [Option<usize>; 2],
    /// No retry carried out and no revision taken so far.
    followed_plan: bool,
}

/// The two-finger gripper with the cloth's springs and masses, for its friction-bounded hold.
struct Hold {
    gripper: TwoFinger,
    springs: Vec<ClothSpring>,
    masses_kg: Vec<f64>,
    stretch_hz: f64,
}

/// A gripper closed on the cloth: the planned point's gripper, and its positioning error.
struct Closed {
    gripper: Gripper,
    error_cm: [f64; 2],
}

/// `p` shifted by the positioning error `e` in the table plane (unchanged when there is none).
fn shifted(p: [f64; 3], e: [f64; 2]) -> [f64; 3] {
    if e == [0.0, 0.0] {
        p
    } else {
        [p[0] + e[0], p[1], p[2] + e[1]]
    }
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

    /// Moves the grippers to `targets`, turned by `turn` from their grasp, over the next step
    /// and steps.
    fn step(
        &mut self,
        k: usize,
        targets: [[f64; 3]; 2],
        turn: Turn,
        observer: &mut dyn FoldObserver,
    ) -> Result<(), FoldFailure> {
        for arm in 0..2 {
            self.world
                .set_next_kinematic_pose(self.grippers[arm], targets[arm], turn);
        }
        if self.held.iter().any(|h| !h.is_empty()) {
            self.world.wake_cloth();
        }
        self.world.step().map_err(|e| FoldFailure::Physics {
            fold: k,
            reason: e.to_string(),
        })?;
        self.gripper_cm = targets;
        let positions = self.world.positions_cm();
        self.let_go_of_pulled(&positions, observer);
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

    /// The two-finger gripper's hold: each arm lets go of the particles pulled out of it
    /// ([`TwoFinger::slipping`]), and their grasp's record counts them as slipped.
    fn let_go_of_pulled(&mut self, positions: &[[f64; 3]], observer: &mut dyn FoldObserver) {
        let Some(hold) = &self.two_finger else {
            return;
        };
        for arm in 0..2 {
            if self.held[arm].is_empty() {
                continue;
            }
            let mut mask = vec![false; positions.len()];
            for h in &self.held[arm] {
                mask[h.particle as usize] = true;
            }
            let slipping = hold.gripper.slipping(
                positions,
                &hold.springs,
                &hold.masses_kg,
                hold.stretch_hz,
                &mask,
            );
            if slipping.is_empty() {
                continue;
            }
            for &i in &slipping {
                self.world.detach_particle(i as usize);
            }
            self.held[arm].retain(|h| slipping.binary_search(&h.particle).is_err());
            let now = self.time_secs();
            if let Some(record) = self.active[arm].map(|r| &mut self.grasps[r]) {
                record.outcome = match record.outcome {
                    GraspOutcome::Slipped {
                        particles,
                        slipped,
                        first_secs,
                    } => GraspOutcome::Slipped {
                        particles,
                        slipped: slipped + slipping.len(),
                        first_secs,
                    },
                    _ => GraspOutcome::Slipped {
                        particles: record.particles.len(),
                        slipped: slipping.len(),
                        first_secs: now,
                    },
                };
            }
            observer.event(
                now,
                &format!(
                    "{} particles slipped out of the {} gripper ({} still held)",
                    slipping.len(),
                    ARM_NAMES[arm],
                    self.held[arm].len()
                ),
            );
        }
    }

    /// Fold `k` of `folds` (its arms in `assignments[k]`), then what `supervisor` says after it:
    /// retries carried out as further passes of the fold, or the remaining folds revised (each
    /// revised fold with its arms assigned; one the arms cannot carry out leaves the one it
    /// replaces). At most [`MAX_TRIES`] tries.
    fn supervised_fold(
        &mut self,
        k: usize,
        folds: &mut [Fold],
        assignments: &mut [FeasiblePasses],
        supervisor: &mut dyn FoldSupervisor,
        observer: &mut dyn FoldObserver,
    ) -> Result<ExecutedFold, FoldFailure> {
        let start_steps = self.world.steps();
        let mut done = ExecutedFold {
            name: folds[k].name.clone(),
            line: folds[k].line,
            tries: 0,
            grasps_cm: Vec::new(),
            grippers: Vec::new(),
            before_cm: self.world.positions_cm(),
            after_cm: Vec::new(),
            max_slip_cm: 0.0,
            steps: 0,
        };
        let mut current = (folds[k].clone(), assignments[k].clone());
        let mut passes_done = 0;
        loop {
            self.passes(k, passes_done, &current.0, &current.1, &mut done, observer)?;
            passes_done += current.1.passes.len();
            done.tries += 1;
            if done.tries >= MAX_TRIES {
                break;
            }
            let positions = self.world.positions_cm();
            let now = self.time_secs();
            let settled = SettledFold {
                index: k,
                fold: &current.0,
                tries: done.tries,
                remaining: &folds[k + 1..],
                positions_cm: &positions,
                time_secs: now,
            };
            let next = supervisor.after_fold(&settled, observer);
            match next {
                Supervision::Continue => break,
                Supervision::Revise(revised) => {
                    for (j, fold) in revised.into_iter().enumerate() {
                        let index = k + 1 + j;
                        if index >= folds.len() {
                            break;
                        }
                        match assign_fold(self.category, index, &fold, self.params) {
                            Ok(arms) => {
                                folds[index] = fold;
                                assignments[index] = arms;
                                self.followed_plan = false;
                            }
                            Err(e) => observer
                                .event(now, &format!("revised {e}; the fold stays as planned")),
                        }
                    }
                    break;
                }
                Supervision::Retry(retry) => {
                    match assign_fold(self.category, k, &retry, self.params) {
                        Ok(arms) => {
                            current = (retry, arms);
                            self.followed_plan = false;
                        }
                        Err(e) => {
                            observer.event(now, &format!("retry of {e}; not retried"));
                            break;
                        }
                    }
                }
            }
        }
        done.after_cm = self.world.positions_cm();
        done.steps = self.world.steps() - start_steps;
        Ok(done)
    }

    /// The passes of `fold` (try `done.tries + 1` of the plan's fold `k`; `first_pass` passes of
    /// it done before), each carried out with the first of its feasible graspings whose grippers
    /// all close on cloth, or, after the first pass, left out when none does; what they grasped
    /// and slipped added to `done`.
    fn passes(
        &mut self,
        k: usize,
        first_pass: usize,
        fold: &Fold,
        passes: &FeasiblePasses,
        done: &mut ExecutedFold,
        observer: &mut dyn FoldObserver,
    ) -> Result<(), FoldFailure> {
        let count = passes.passes.len();
        for (p, options) in passes.passes.iter().enumerate() {
            let mut name = if count == 1 {
                fold.name.clone()
            } else {
                format!("{}, pass {} of {}", fold.name, p + 1, count)
            };
            if done.tries > 0 {
                name = format!("{name}, try {}", done.tries + 1);
            }
            let positions = self.world.positions_cm();
            let (grasping, closed) =
                match self.close_grippers(k, first_pass + p, &positions, options, observer) {
                    Ok(closed) => closed,
                    Err(FoldFailure::GraspMissed { .. }) if p > 0 => {
                        let what = "every grasp option closed on no cloth; the pass is left out";
                        observer.event(self.time_secs(), &format!("{name}: {what}"));
                        continue;
                    }
                    Err(e) => return Err(e),
                };
            let slip_cm =
                self.pass(k, fold.line, &name, &positions, grasping, &closed, observer)?;
            done.grasps_cm.extend(&grasping.grasps_cm);
            done.grippers.extend(closed.into_iter().map(|c| c.gripper));
            done.max_slip_cm = done.max_slip_cm.max(slip_cm);
        }
        Ok(())
    }

    /// What the gripper of grasp `index` takes closing at `point` on the cloth at
    /// `positions`, with its positioning error.
    fn close(
        &self,
        positions: &[[f64; 3]],
        point: [f64; 2],
        arm: usize,
        index: GraspIndex,
    ) -> Closed {
        let (error_cm, grasped) = match &self.two_finger {
            None => {
                let r = self.params.grasp_radius_cm;
                let grasped = (0..positions.len() as u32)
                    .filter(|&i| dist(top_view(positions[i as usize]), point) <= r)
                    .collect();
                ([0.0, 0.0], grasped)
            }
            Some(hold) => {
                let e = positioning_error_cm(self.seed, index, self.params.positioning_sigma_cm);
                let at = [point[0] + e[0], point[1] + e[1]];
                let taken = hold.gripper.close(positions, self.triangles, at);
                (e, taken.particles)
            }
        };
        Closed {
            gripper: Gripper { arm, grasped },
            error_cm,
        }
    }

    /// Keeps the record of a grasp of option `option` of pass `pass` of fold `k`, shows it to
    /// the observer, and returns its index.
    fn record_grasp(
        &mut self,
        (k, pass, option): (usize, usize, usize),
        planned_cm: [f64; 2],
        closed: &Closed,
        outcome: GraspOutcome,
        positions: &[[f64; 3]],
        observer: &mut dyn FoldObserver,
    ) -> usize {
        self.grasps.push(GraspRecord {
            fold: k,
            pass,
            option,
            arm: closed.gripper.arm,
            planned_cm,
            error_cm: closed.error_cm,
            particles: closed.gripper.grasped.clone(),
            outcome,
        });
        let record = self.grasps.last().expect("just pushed");
        observer.grasp(self.time_secs(), record, positions);
        self.grasps.len() - 1
    }

    /// The first of `options` of pass `pass` whose every gripper closes on cloth (the particles
    /// at `positions`), with what each took; an option with an empty gripper is logged and
    /// passed over. When every option has one, the first option's empty gripper is the failure.
    fn close_grippers<'g>(
        &mut self,
        k: usize,
        pass: usize,
        positions: &[[f64; 3]],
        options: &'g PassOptions,
        observer: &mut dyn FoldObserver,
    ) -> Result<(&'g Grasping, Vec<Closed>), FoldFailure> {
        let radius_cm = match &self.two_finger {
            None => self.params.grasp_radius_cm,
            Some(hold) => hold.gripper.footprint_radius_cm(),
        };
        let mut first_miss = None;
        for (o, grasping) in options.options.iter().enumerate() {
            let closed: Vec<Closed> = grasping
                .grasps_cm
                .iter()
                .zip(&grasping.arms)
                .enumerate()
                .map(|(g, (&point, &arm))| {
                    let index = GraspIndex {
                        fold: k,
                        pass,
                        option: o,
                        gripper: g,
                    };
                    self.close(positions, point, arm, index)
                })
                .collect();
            let empty = closed.iter().position(|c| c.gripper.grasped.is_empty());
            for (c, &planned) in closed.iter().zip(&grasping.grasps_cm) {
                let n = c.gripper.grasped.len();
                let outcome = match (empty, n) {
                    (_, 0) => GraspOutcome::Empty,
                    (None, _) => GraspOutcome::Held { particles: n },
                    (Some(_), _) => GraspOutcome::PassedOver { particles: n },
                };
                let record =
                    self.record_grasp((k, pass, o), planned, c, outcome, positions, observer);
                if empty.is_none() {
                    self.active[c.gripper.arm] = Some(record);
                }
            }
            match empty {
                None => return Ok((grasping, closed)),
                Some(gripper) => {
                    let miss = FoldFailure::GraspMissed {
                        fold: k,
                        gripper,
                        radius_cm,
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

    /// One pass of fold `k` over `line` with the grippers `closed` on the cloth (at `before`)
    /// at the points of `grasping`: carry, release, settle. The largest slip.
    #[allow(clippy::too_many_arguments)]
    fn pass(
        &mut self,
        k: usize,
        line: FoldLine,
        name: &str,
        before: &[[f64; 3]],
        grasping: &Grasping,
        closed: &[Closed],
        observer: &mut dyn FoldObserver,
    ) -> Result<f64, FoldFailure> {
        let arms = &grasping.arms[..];
        let grippers: Vec<&Gripper> = closed.iter().map(|c| &c.gripper).collect();
        let errors: Vec<[f64; 2]> = closed.iter().map(|c| c.error_cm).collect();
        // Each gripper closes on the top of the cloth at its grasp point.
        let starts: Vec<[f64; 3]> = grasping
            .grasps_cm
            .iter()
            .zip(&grippers)
            .map(|(point, gripper)| {
                let top = gripper
                    .grasped
                    .iter()
                    .map(|&i| before[i as usize][1])
                    .fold(f64::NEG_INFINITY, f64::max);
                [point[0], top, point[1]]
            })
            .collect();
        let motion = self.params.g_fold(self.category, k, line, starts.clone());
        // The grippers reach their grasp points, off by their positioning errors (the cloth
        // does not move meanwhile).
        let mut targets = self.gripper_cm;
        for (g, gripper) in grippers.iter().enumerate() {
            targets[gripper.arm] = shifted(starts[g], errors[g]);
            self.world
                .set_body_translation(self.grippers[gripper.arm], targets[gripper.arm]);
        }
        self.gripper_cm = targets;
        for gripper in &grippers {
            let body = self.grippers[gripper.arm];
            let at = targets[gripper.arm];
            for &i in &gripper.grasped {
                self.world.attach_particle(i as usize, body);
                let p = before[i as usize];
                self.held[gripper.arm].push(HeldParticle {
                    particle: i,
                    offset_cm: [p[0] - at[0], p[1] - at[1], p[2] - at[2]],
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
                targets[gripper.arm] = shifted(motion.position_cm(g, t), errors[g]);
            }
            self.step(k, targets, motion.turn(t), observer)?;
        }
        let turn = motion.turn(steps as f64 * dt);
        // Slip: a grasped particle away from its place in the gripper (a solver failure: the
        // attachment is rigid), or a gripper that lost all it took to its friction bound.
        let positions = self.world.positions_cm();
        let mut max_slip_cm: f64 = 0.0;
        for gripper in &grippers {
            if self.held[gripper.arm].is_empty() {
                return Err(FoldFailure::GraspLost {
                    fold: k,
                    gripper: gripper.arm,
                    particles: gripper.grasped.len(),
                });
            }
            let at = self.gripper_cm[gripper.arm];
            let mut slipped = 0;
            let mut worst: f64 = 0.0;
            for held in &self.held[gripper.arm] {
                let p = positions[held.particle as usize];
                let offset = turn.apply(held.offset_cm);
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
        for gripper in &grippers {
            for h in &self.held[gripper.arm] {
                self.world.detach_particle(h.particle as usize);
            }
            self.held[gripper.arm].clear();
            if let Some(r) = self.active[gripper.arm].take() {
                observer.grasp(self.time_secs(), &self.grasps[r], &positions);
            }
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
            self.step(k, targets, Turn::NONE, observer)?;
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
    use crate::fold_plan::{Pass, plan_folds};
    use crate::fold_score::{ideal_fold_cm, moved_on_top_fraction, silhouette_iou, top_view_cm};
    use crate::folding::fixtures::flat_towel;
    use crate::folding::{NoObserver, OpenLoop};
    use garment::Category;

    /// The first fold of a terry towel's plan from `landmarks`, executed with seed 0.
    fn first_towel_fold(
        mesh: &ClothMesh,
        start: &[[f64; 3]],
        landmarks: &[[f64; 2]],
        params: &FoldingParams,
    ) -> (FoldPlan, Execution) {
        let mut plan = plan_folds(Category::Towel, landmarks, params.grasp_inset_cm).unwrap();
        plan.folds.truncate(1);
        let fabric = FabricPreset::Terry.physics();
        let run = execute(
            mesh,
            &fabric,
            Table::default(),
            start,
            &plan,
            params,
            0,
            &mut NoObserver,
            &mut OpenLoop,
        );
        (plan, run)
    }

    #[test]
    fn a_towel_folded_in_half_from_true_landmarks_matches_the_ideal_with_the_moved_half_on_top() {
        let (mesh, start, landmarks) = flat_towel(30.0, 45.0, 1.25);
        let (plan, run) = first_towel_fold(&mesh, &start, &landmarks, &FoldingParams::default());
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
        // The default two-finger gripper: two grasps, off their points, held to the release.
        assert_eq!(run.grasps.len(), 2);
        for (grasp, gripper) in run.grasps.iter().zip(&fold.grippers) {
            assert_ne!(grasp.error_cm, [0.0, 0.0]);
            assert_eq!(grasp.particles, gripper.grasped);
            assert_eq!(
                grasp.outcome,
                GraspOutcome::Held {
                    particles: gripper.grasped.len()
                }
            );
            // The cloth in the gripper turns over with the flap and lands mirrored, near its
            // ideal places but for the positioning error and the overshoot (let go at the
            // mirror image and held unturned, the outer half of the grip lands inwards: the
            // first gripper's particles lie 2.3 cm off on average).
            let mean_error_cm = gripper
                .grasped
                .iter()
                .map(|&i| dist(top_view(fold.after_cm[i as usize]), ideal[i as usize]))
                .sum::<f64>()
                / gripper.grasped.len() as f64;
            assert!(mean_error_cm <= 1.75, "{mean_error_cm}");
        }
    }

    #[test]
    fn a_flap_pulled_beyond_a_weak_grip_slips_out() {
        let (mesh, start, landmarks) = flat_towel(16.0, 24.0, 2.0);
        // 1 mN of grip: far less than the flap's weight (about 0.1 N) pulls.
        let params = FoldingParams {
            grip_force_n: 0.001,
            ..FoldingParams::default()
        };
        let (_, run) = first_towel_fold(&mesh, &start, &landmarks, &params);
        assert!(
            matches!(run.failure, Some(FoldFailure::GraspLost { fold: 0, .. })),
            "{:?}",
            run.failure
        );
        assert!(run.folds.is_empty());
        let slipped: Vec<&GraspRecord> = run
            .grasps
            .iter()
            .filter(|g| matches!(g.outcome, GraspOutcome::Slipped { .. }))
            .collect();
        assert!(!slipped.is_empty(), "{:?}", run.grasps);
        for g in slipped {
            let GraspOutcome::Slipped {
                particles,
                slipped,
                first_secs,
            } = g.outcome
            else {
                unreachable!()
            };
            assert_eq!(particles, g.particles.len());
            assert!(slipped >= 1 && slipped <= particles);
            assert!(first_secs > 0.0 && first_secs <= run.sim_secs);
        }
    }

    #[test]
    fn an_option_whose_gripper_closes_on_no_cloth_is_passed_over_for_the_next() {
        let (mesh, start, landmarks) = flat_towel(16.0, 24.0, 2.0);
        let fabric = FabricPreset::Terry.physics();
        // The ideal gripper: no positioning error, so the next option grasps as the first
        // option of the plain plan does.
        let params = FoldingParams::default().ideal();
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
                0,
                &mut NoObserver,
                &mut OpenLoop,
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
        assert_eq!(passed.grasps[0].outcome, GraspOutcome::Empty);
        assert!(matches!(
            passed.grasps[1].outcome,
            GraspOutcome::PassedOver { .. }
        ));
        let taken = |g: &[GraspRecord]| -> Vec<(Vec<u32>, GraspOutcome)> {
            g.iter().map(|g| (g.particles.clone(), g.outcome)).collect()
        };
        assert_eq!(taken(&passed.grasps[2..]), taken(&plain.grasps));
        assert!(passed.grasps[2..].iter().all(|g| g.option == 1));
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
        // After the fold's first pass, a pass whose every option closes on no cloth (here its
        // one option, at the point beyond the corner, which the first pass has carried away) is
        // left out: no failure, and the same fold, bit for bit, with that grasp recorded empty.
        let mut second = plan.clone();
        second.folds[0].passes.push(Pass {
            grasp_options_cm: vec![vec![off]],
        });
        let left_out = run(&second);
        assert_eq!(left_out.failure, None);
        assert_eq!(left_out.steps, plain.steps);
        assert_eq!(left_out.final_cm, plain.final_cm);
        let extra: Vec<&GraspRecord> = left_out.grasps.iter().filter(|g| g.pass == 1).collect();
        assert_eq!(extra.len(), 1);
        assert_eq!((extra[0].fold, extra[0].outcome), (0, GraspOutcome::Empty));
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
                0,
                &mut NoObserver,
                &mut OpenLoop,
            )
        };
        let here = run();
        let there = std::thread::scope(|s| s.spawn(run).join().unwrap());
        assert_eq!(here.failure, None);
        assert_eq!(here.folds.len(), 2);
        assert_eq!(here.steps, there.steps);
        assert_eq!(here.final_cm, there.final_cm);
    }

    /// A supervisor that answers its looks from a script (then goes on), and keeps what it was
    /// shown: the fold's index, its tries so far, how many folds remained, and the name of the
    /// fold as last carried out.
    struct Scripted {
        script: Vec<Supervision>,
        seen: Vec<(usize, usize, usize, String)>,
    }

    impl FoldSupervisor for Scripted {
        fn after_fold(
            &mut self,
            settled: &SettledFold<'_>,
            _observer: &mut dyn FoldObserver,
        ) -> Supervision {
            let s = settled;
            self.seen
                .push((s.index, s.tries, s.remaining.len(), s.fold.name.clone()));
            if self.script.is_empty() {
                Supervision::Continue
            } else {
                self.script.remove(0)
            }
        }
    }

    /// `fold` undone: across its line the other way, held where its first option's points land.
    fn folded_back(fold: &Fold) -> Fold {
        let line = fold.line;
        Fold {
            name: "back".to_string(),
            line: FoldLine {
                point_cm: line.point_cm,
                normal: [-line.normal[0], -line.normal[1]],
            },
            passes: vec![Pass {
                grasp_options_cm: vec![
                    fold.passes[0].grasp_options_cm[0]
                        .iter()
                        .map(|&g| line.mirror(g))
                        .collect(),
                ],
            }],
        }
    }

    /// A small towel, its two-fold plan and the ideal gripper.
    fn small_towel() -> (ClothMesh, Vec<[f64; 3]>, FoldPlan, FoldingParams) {
        let (mesh, start, landmarks) = flat_towel(16.0, 24.0, 2.0);
        let params = FoldingParams::default().ideal();
        let plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        (mesh, start, plan, params)
    }

    fn supervised(
        mesh: &ClothMesh,
        start: &[[f64; 3]],
        plan: &FoldPlan,
        params: &FoldingParams,
        supervisor: &mut dyn FoldSupervisor,
    ) -> Execution {
        let fabric = FabricPreset::Terry.physics();
        let table = Table::default();
        execute(
            mesh,
            &fabric,
            table,
            start,
            plan,
            params,
            0,
            &mut NoObserver,
            supervisor,
        )
    }

    #[test]
    fn a_retry_is_more_passes_of_its_fold_and_a_revision_replaces_the_next_fold() {
        let (mesh, start, plan, params) = small_towel();
        // Retry the first fold by folding the flap back, then revise the second into the first
        // fold once more.
        let first = &plan.folds[0];
        let back = folded_back(first);
        let again = Fold {
            name: "again".to_string(),
            ..first.clone()
        };
        let mut supervisor = Scripted {
            script: vec![
                Supervision::Retry(back),
                Supervision::Revise(vec![again.clone()]),
            ],
            seen: Vec::new(),
        };
        let run = supervised(&mesh, &start, &plan, &params, &mut supervisor);
        assert_eq!(run.failure, None);
        // Looks after the first fold's two tries and after the second fold.
        let seen =
            |index, tries, remaining, name: &str| (index, tries, remaining, name.to_string());
        assert_eq!(
            supervisor.seen,
            vec![
                seen(0, 1, 1, &first.name),
                seen(0, 2, 1, "back"),
                seen(1, 1, 0, "again")
            ]
        );
        assert_eq!(run.folds.len(), 2);
        let [done, revised] = [&run.folds[0], &run.folds[1]];
        assert_eq!(
            (done.tries, done.name.as_str()),
            (1 + 1, first.name.as_str())
        );
        assert_eq!(done.grasps_cm.len(), 4, "two grasps a try");
        let moved_before = done
            .before_cm
            .iter()
            .zip(&start)
            .map(|(p, q)| crate::geometry::dist3(*p, *q))
            .fold(0.0, f64::max);
        assert!(
            moved_before < 1e-4,
            "the fold starts from the start: {moved_before}"
        );
        assert_eq!((revised.name.as_str(), revised.line), ("again", again.line));
        // The retry's grasps are recorded as the fold's second pass.
        assert!(run.grasps.iter().any(|g| g.fold == 0 && g.pass == 1));
        assert!(!run.followed_plan);
        // A revision alone leaves the plan too.
        let mut revising = Scripted {
            script: vec![Supervision::Revise(vec![again])],
            seen: Vec::new(),
        };
        let revised = supervised(&mesh, &start, &plan, &params, &mut revising);
        assert_eq!(revised.folds[0].tries, 1);
        assert!(!revised.followed_plan);
    }

    #[test]
    fn a_supervisor_that_only_watches_leaves_the_open_loops_execution() {
        let (mesh, start, plan, params) = small_towel();
        let open = supervised(&mesh, &start, &plan, &params, &mut OpenLoop);
        let mut watching = Scripted {
            script: Vec::new(),
            seen: Vec::new(),
        };
        let watched = supervised(&mesh, &start, &plan, &params, &mut watching);
        assert_eq!(watching.seen.len(), 2, "it looked after each fold");
        assert!(open.followed_plan && watched.followed_plan);
        assert_eq!(watched, open);
    }

    #[test]
    fn a_revision_the_arms_cannot_reach_leaves_the_plan_and_retries_stop_at_the_bound() {
        let (mesh, start, plan, params) = small_towel();
        let mut unreachable = plan.folds[1].clone();
        unreachable.name = "out of reach".to_string();
        for option in &mut unreachable.passes[0].grasp_options_cm {
            for g in option.iter_mut() {
                g[1] -= 500.0;
            }
        }
        let mut one_fold = plan.clone();
        one_fold.folds.truncate(1);
        // Back and forth, for ever.
        let (first, back) = (plan.folds[0].clone(), folded_back(&plan.folds[0]));
        let mut endless = Scripted {
            script: (0..2 * MAX_TRIES)
                .map(|i| {
                    Supervision::Retry(if i % 2 == 0 {
                        back.clone()
                    } else {
                        first.clone()
                    })
                })
                .collect(),
            seen: Vec::new(),
        };
        let retried = supervised(&mesh, &start, &one_fold, &params, &mut endless);
        assert_eq!(retried.folds.first().map(|f| f.tries), Some(MAX_TRIES));
        assert_eq!(endless.seen.len(), MAX_TRIES - 1);
        let mut revising = Scripted {
            script: vec![Supervision::Revise(vec![unreachable])],
            seen: Vec::new(),
        };
        let kept = supervised(&mesh, &start, &plan, &params, &mut revising);
        assert_eq!(kept.failure, None);
        assert_eq!(kept.folds[1].name, plan.folds[1].name);
        assert_eq!(kept.folds[1].line, plan.folds[1].line);
        // A revision refused is no departure from the plan.
        assert!(kept.followed_plan);
        assert_eq!(
            kept,
            supervised(&mesh, &start, &plan, &params, &mut OpenLoop)
        );
    }
}
