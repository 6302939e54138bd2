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

/// A fold that has just settled, as a supervisor is shown it.
#[derive(Debug, Clone, Copy)]
pub struct SettledFold<'a> {
    /// Its index in the plan, from 0.
    pub index: usize,
    /// The fold as last carried out: the plan's, a revision of it, or the last retry.
    pub fold: &'a Fold,
    /// How many times its passes were carried out so far: 1 after the planned ones.
    pub tries: usize,
    /// The folds still to come.
    pub remaining: &'a [Fold],
    /// The cloth as it settled, and when.
    pub positions_cm: &'a [[f64; 3]],
    pub time_secs: f64,
}

/// Decides, after each fold, what the arms do next.
pub trait FoldSupervisor {
    /// What comes after `settled`; the supervisor may log to `observer`.
    fn after_fold(
        &mut self,
        settled: &SettledFold<'_>,
        observer: &mut dyn FoldObserver,
    ) -> Supervision;
}

/// The open loop: every fold as planned from the first image.
#[derive(Debug, Clone, Copy, Default)]
pub struct OpenLoop;

impl FoldSupervisor for OpenLoop {
    fn after_fold(
        &mut self,
        _settled: &SettledFold<'_>,
        _observer: &mut dyn FoldObserver,
    ) -> Supervision {
        Supervision::Continue
    }
}
