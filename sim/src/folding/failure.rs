//! Why a fold attempt stops: the typed failure every fold attempt ends with when it does not
//! complete (never a panic).

use serde::{Deserialize, Serialize};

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
        "fold {}: gripper {gripper} closed on no cloth within {radius_cm} cm of its grasp point",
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
    #[error(
        "fold {}: all {particles} particles slipped out of gripper {gripper} (pulled beyond its \
         grip)",
        .fold + 1
    )]
    GraspLost {
        fold: usize,
        gripper: usize,
        particles: usize,
    },
    #[error("fold {}: the simulation became unhealthy: {reason}", .fold + 1)]
    Physics { fold: usize, reason: String },
}
