//! What became of each grasp of an attempt: where the gripper closed (the planned point and its
//! positioning error), the particles it took, and its outcome (held, slipped, empty, or passed
//! over with its option). Kept by the execution and shown to the [`FoldObserver`].
//!
//! [`FoldObserver`]: super::FoldObserver

use serde::{Deserialize, Serialize};

/// One closing of one gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspRecord {
    /// The fold, its pass and the pass's grasp option, from 0.
    pub fold: usize,
    pub pass: usize,
    pub option: usize,
    pub arm: usize,
    /// The planned grasp point, (X, Z) cm.
    pub planned_cm: [f64; 2],
    /// The positioning error: the gripper closed at `planned_cm + error_cm`.
    pub error_cm: [f64; 2],
    /// The particles it took.
    pub particles: Vec<u32>,
    pub outcome: GraspOutcome,
}

/// How a grasp ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GraspOutcome {
    /// Every taken particle stayed in the gripper until the release.
    Held { particles: usize },
    /// `slipped` of the `particles` taken were pulled out of the grip, the first at
    /// `first_secs` of simulated time.
    Slipped {
        particles: usize,
        slipped: usize,
        first_secs: f64,
    },
    /// The gripper closed on nothing.
    Empty,
    /// The gripper took cloth, but another gripper of its option closed on nothing, so it
    /// opened again and the pass's next option was tried.
    PassedOver { particles: usize },
}

impl GraspOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            GraspOutcome::Held { .. } => "held",
            GraspOutcome::Slipped { .. } => "slipped",
            GraspOutcome::Empty => "empty",
            GraspOutcome::PassedOver { .. } => "passed over",
        }
    }
}
