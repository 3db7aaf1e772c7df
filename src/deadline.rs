//! When long work must stop: a point in time and a cancellation flag, checked between units of
//! work (plans, and inside a plan between its seeds), never inside Newton's iteration.
//!
//! Pure: reading the clock is the only thing it does. The compute pool sets the flag when the
//! request that asked for the work is gone (its timeout fired or its client left), so work that
//! nobody waits for stops within a few seeds' polishing.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A deadline with a cancellation flag.
#[derive(Debug, Clone)]
pub struct Deadline {
    at: Option<Instant>,
    cancelled: Arc<AtomicBool>,
}

/// The work was stopped: its deadline passed or it was cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the work was stopped at its deadline")]
pub struct Stopped;

impl Deadline {
    /// A deadline that never passes (until cancelled).
    pub fn never() -> Self {
        Self { at: None, cancelled: Arc::new(AtomicBool::new(false)) }
    }

    /// A deadline `after` from now.
    pub fn after(after: Duration) -> Self {
        Self { at: Instant::now().checked_add(after), cancelled: Arc::new(AtomicBool::new(false)) }
    }

    /// A deadline at `at`.
    pub fn at(at: Instant) -> Self {
        Self { at: Some(at), cancelled: Arc::new(AtomicBool::new(false)) }
    }

    /// The same deadline brought forward to `at` if that is sooner, cancelled with this one: for a
    /// stage of the work that must leave time for the next.
    pub fn sooner(&self, at: Instant) -> Self {
        Self { at: Some(self.at.map_or(at, |mine| mine.min(at))), cancelled: Arc::clone(&self.cancelled) }
    }

    /// The time left until the deadline, if it has a time.
    pub fn remaining(&self) -> Option<Duration> {
        self.at.map(|at| at.saturating_duration_since(Instant::now()))
    }

    /// Stops the work from now on.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether the work was cancelled: one atomic load, cheap enough for every step of a loop
    /// (reading the clock is not). The compute pool cancels the work of a request that timed out.
    pub fn cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Whether the work should stop.
    pub fn expired(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed) || self.at.is_some_and(|at| Instant::now() >= at)
    }

    /// `Err(Stopped)` when the work should stop: for `?` between units of work.
    pub fn check(&self) -> Result<(), Stopped> {
        if self.expired() { Err(Stopped) } else { Ok(()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deadline_expires_when_its_time_passes_or_when_cancelled() {
        assert!(!Deadline::never().expired());
        assert!(Deadline::after(Duration::ZERO).expired());
        let d = Deadline::after(Duration::from_secs(3600));
        assert_eq!(d.check(), Ok(()));
        d.clone().cancel();
        assert_eq!(d.check(), Err(Stopped), "a clone shares the flag");
        assert!(!Deadline::after(Duration::MAX).expired(), "an unrepresentable instant is never");
    }
}
