//! Progress of the long steps (generation, evaluation, folding), reported to an observer the
//! caller implements: the binary draws progress bars and prints notes; a library user may log,
//! or ignore them with [`NoProgress`].

/// Watches the harness's long steps. Called from worker threads, so it must be `Sync`.
pub trait Progress: Sync {
    /// A step of `total` `items` (e.g. "samples") begins, called `title`.
    fn start(&self, _title: &str, _total: usize, _items: &str) {}
    /// One more item of the current step is done.
    fn advance(&self) {}
    /// The current step is done.
    fn finish(&self) {}
    /// Something the user should know that is not an error (e.g. samples that could not be
    /// generated).
    fn note(&self, _text: &str) {}
}

/// Progress that nobody watches.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}
