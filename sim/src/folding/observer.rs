//! Watching an execution: every simulated step is reported to a [`FoldObserver`] as a
//! [`FoldFrame`], with the start of each pass and the events of the attempt (grasps, misses,
//! releases, failures). Recordings and progress bars implement it; [`NoObserver`] watches nothing.

use crate::arm::ArmPose;
use crate::g_fold::GFold;

use super::grasp_record::GraspRecord;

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
    /// A pass of fold `_fold` begins (a fold has one or more): its motion, and which arm drives
    /// each of its grippers.
    fn fold_started(&mut self, _time_secs: f64, _fold: usize, _motion: &GFold, _arms: &[usize]) {}
    fn frame(&mut self, _frame: &FoldFrame<'_>) {}
    /// A gripper closed (`_grasp` as it closed, with the cloth at `_positions_cm`), or released
    /// its grasp (`_grasp` with its final outcome, the cloth as it is at the release).
    fn grasp(&mut self, _time_secs: f64, _grasp: &GraspRecord, _positions_cm: &[[f64; 3]]) {}
    fn event(&mut self, _time_secs: f64, _text: &str) {}
}

/// An observer that watches nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl FoldObserver for NoObserver {}
