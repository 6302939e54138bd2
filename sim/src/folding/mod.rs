//! Dual-arm folding in the cloth world: a [`FoldPlan`] is checked against the arms, then carried
//! out fold by fold and pass by pass in rapier, the grippers following g-fold trajectories.
//!
//! - `params`: [`FoldingParams`], the robot (arm bases, reach, tool, clearance), the grippers
//!   (the model, `sim::gripper`, and its parameters; grasp inset, slip bound), the motion (speed, release height, g-fold slack, the release overshoot of each fold:
//!   [`ReleaseOvershoot`]) and
//!   the simulation (step rate, solver iterations, settling, the strain bound after a fold).
//! - `arm_assignment`: [`assign_arms`], for every pass of every fold the grasp options the arms
//!   can carry out (every gripper point of the trajectory within reach, the arms never crossing),
//!   each as a [`Grasping`], in the plan's order ([`FeasiblePasses`], [`PassOptions`]).
//! - `execution`: [`execute`], the simulation: grippers as kinematic bodies holding the grasped
//!   particles by soft-body attachments; the next feasible option of a pass is taken when a
//!   gripper closes on no cloth, and a later pass of a fold none of whose options does is left
//!   out; the result is an [`Execution`] of [`ExecutedFold`]s.
//! - `observer`: [`FoldObserver`], which sees every step as a [`FoldFrame`] and every event
//!   (recordings, progress bars); [`NoObserver`] sees nothing.
//! - `grasp_record`: [`GraspRecord`], every grasp with its positioning error, taken particles
//!   and [`GraspOutcome`] (held, slipped, empty, passed over).
//! - `supervisor`: [`FoldSupervisor`], which looks after each fold and says what comes next
//!   ([`Supervision`]: go on, the remaining folds revised, or the fold retried); [`OpenLoop`]
//!   never looks.
//! - `failure`: [`FoldFailure`], why an attempt stops: a point out of reach or crossing arms,
//!   every feasible option of a pass closing a gripper on no cloth, grasped particles leaving a
//!   gripper (slip) or all pulled out of its grip, or an unhealthy simulation. An attempt never
//!   panics.
//!
//! A fold is scored as a whole, from before its first pass to after its last, by the caller
//! ([`crate::fold_score`]) against the ground-truth fold lines. This module knows nothing of
//! recordings or the recognizer.
//!
//! [`FoldPlan`]: crate::fold_plan::FoldPlan

mod arm_assignment;
mod execution;
mod failure;
#[cfg(test)]
mod fixtures;
mod grasp_record;
mod observer;
mod params;
mod supervisor;

pub use arm_assignment::{FeasiblePasses, Grasping, PassOptions, assign_arms, assign_fold};
pub use execution::{ExecutedFold, Execution, Gripper, MAX_TRIES, execute};
pub use failure::FoldFailure;
pub use grasp_record::{GraspOutcome, GraspRecord};
pub use observer::{FoldFrame, FoldObserver, NoObserver};
pub use params::{FoldingParams, ReleaseOvershoot};
pub use supervisor::{FoldSupervisor, OpenLoop, SettledFold, Supervision};
