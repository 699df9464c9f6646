//! The run context of a method: who hears its progress and how it is told to stop (argmin's
//! observers and OpenTURNS' stop callback, in one small value passed by reference).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};

/// A progress observer: `(done, total)` in the method's own unit (Monte Carlo samples).
pub type Progress<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// What a method is run with besides its options: a progress observer and a cancellation flag.
/// Seeds stay in each method's options, so that a result is fixed by its options alone.
///
/// # Examples
/// ```
/// use std::sync::atomic::AtomicBool;
/// use kinrel::reliability::context::RunContext;
///
/// let stop = AtomicBool::new(false);
/// let report = |done: u64, total: u64| eprintln!("{done}/{total}");
/// let ctx = RunContext::new().with_progress(&report).with_cancel(&stop);
/// assert!(!ctx.is_cancelled());
/// ```
#[derive(Clone, Copy, Default)]
pub struct RunContext<'a> {
    progress: Option<Progress<'a>>,
    cancel: Option<&'a AtomicBool>,
}

impl std::fmt::Debug for RunContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunContext")
            .field("progress", &self.progress.is_some())
            .field("cancelled", &self.is_cancelled())
            .finish()
    }
}

impl<'a> RunContext<'a> {
    /// No observer, no cancellation.
    pub const fn new() -> Self {
        Self { progress: None, cancel: None }
    }

    /// The same context reporting progress to `f`.
    #[must_use]
    pub fn with_progress(mut self, f: Progress<'a>) -> Self {
        self.progress = Some(f);
        self
    }

    /// The same context stopping once `flag` is set (checked between blocks of work).
    #[must_use]
    pub fn with_cancel(mut self, flag: &'a AtomicBool) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// The same context without its progress observer (for inner runs whose progress would
    /// confuse the outer one), keeping the cancellation flag.
    #[must_use]
    pub fn without_progress(&self) -> Self {
        Self { progress: None, cancel: self.cancel }
    }

    /// Reports progress.
    #[inline]
    pub fn progress(&self, done: u64, total: u64) {
        if let Some(f) = self.progress {
            f(done, total);
        }
    }

    /// Whether the run was asked to stop.
    #[inline]
    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// [`Error::Cancelled`] naming `what` once the run was asked to stop.
    ///
    /// # Errors
    /// When the cancellation flag is set.
    pub fn check(&self, what: &str) -> Result<()> {
        if self.is_cancelled() { Err(Error::Cancelled { what: what.to_owned() }) } else { Ok(()) }
    }
}
