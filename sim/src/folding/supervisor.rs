//! Closing the loop: after each fold has settled, a [`FoldSupervisor`] looks at the cloth as its
//! robot can and says what the arms do next: go on with the plan, go on with the remaining folds
//! revised from what it saw, or first carry out more passes of the same fold (a retry). How it
//! looks (the harness renders the camera's view and recognises the folded state) is not this
//! module's business: it hands over the cloth's particles, which a supervisor must only use as a
//! camera would. [`OpenLoop`] never looks: the plan as made from the first image.

use crate::fold_plan::Fold;

use super::observer::FoldObserver;

/// What the arms do after a fold.
#[derive(Debug, Clone, PartialEq)]
pub enum Supervision {
    /// The remaining folds, as they stand.
    Continue,
    /// The remaining folds replaced by these (revised from what was seen). A revised fold the
    /// arms cannot carry out gives way to the one it replaced.
    Revise(Vec<Fold>),
    /// More passes of the same fold first: the given fold's line and passes, carried out as
    /// further passes of the fold just done (scored with it), after which the supervisor looks
    /// again. A retry the arms cannot carry out is skipped.
    Retry(Fold),
}

/// Decides, after each fold, what the arms do next.
pub trait FoldSupervisor {
    /// Fold `fold` (from 0; `tries` passes sequences so far, 1 after its planned passes) has
    /// settled with the cloth at `positions_cm` at `time_secs`; `remaining` are the folds still
    /// to come. The supervisor may log to `observer`.
    fn after_fold(
        &mut self,
        fold: usize,
        tries: usize,
        remaining: &[Fold],
        positions_cm: &[[f64; 3]],
        time_secs: f64,
        observer: &mut dyn FoldObserver,
    ) -> Supervision;
}

/// The open loop: every fold as planned from the first image.
#[derive(Debug, Clone, Copy, Default)]
pub struct OpenLoop;

impl FoldSupervisor for OpenLoop {
    fn after_fold(
        &mut self,
        _fold: usize,
        _tries: usize,
        _remaining: &[Fold],
        _positions_cm: &[[f64; 3]],
        _time_secs: f64,
        _observer: &mut dyn FoldObserver,
    ) -> Supervision {
        Supervision::Continue
    }
}
