//! The compute pool: the one door to CPU-heavy work (routes, tables, plans with samples or an
//! export; a plain plan is cheaper than the hand-over and runs where it was received).
//!
//! Handlers run on tokio's worker threads, which must stay free to accept connections and answer
//! `/healthz` while a large table computes. So heavy work runs on a rayon pool of its own, sized to
//! the machine's cores, and the handler awaits its result. Two things bound it:
//! - **Admission**: at most `capacity` jobs are queued or running at once; past that a request is
//!   refused at once ([`ComputeError::Busy`], a 503 with `Retry-After`) instead of queueing
//!   without bound.
//! - **Cancellation**: each job gets a [`Deadline`]; when the awaiting request goes away (its
//!   timeout fired, or its client disconnected) the deadline is cancelled, and the job, which checks
//!   it between plans, stops within one plan and frees its slot.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use tokio::sync::oneshot;

use crate::deadline::Deadline;

/// Why a job did not give its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ComputeError {
    /// The pool already has `capacity` jobs queued or running.
    #[error("the compute pool is at capacity")]
    Busy,
    /// The job was dropped before it ran (the pool is shutting down).
    #[error("the compute job was dropped")]
    Dropped,
}

/// A bounded pool of compute threads.
#[derive(Debug)]
pub struct ComputePool {
    pool: rayon::ThreadPool,
    in_flight: Arc<AtomicUsize>,
    capacity: usize,
}

/// Frees a job's place in the pool when the job ends, however it ends.
struct Slot(Arc<AtomicUsize>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Cancels a job's deadline when the request awaiting it goes away before it finished.
struct CancelOnDrop(Option<Deadline>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        if let Some(deadline) = self.0.take() {
            deadline.cancel();
        }
    }
}

/// How much lower than the rest of the service the compute threads run (a `nice` increment).
///
/// The accept loop, `/healthz` and every request's parsing run on tokio's workers; long work runs
/// here. At the same priority the kernel shares the cores evenly between them, so under a flood
/// of costly requests a probe waits for the compute threads' time slices. A few steps lower, the
/// workers preempt them whenever they have something to do, and the compute threads still get
/// every cycle the workers leave.
pub const COMPUTE_NICENESS: i32 = 5;

/// Lowers the calling thread's priority by [`COMPUTE_NICENESS`] (Linux: a thread's own nice
/// value; elsewhere nothing). A failure leaves the thread as it was: only latency is at stake.
fn lower_priority() {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: gettid and setpriority take plain integers and touch only the calling thread's
        // scheduling attributes.
        unsafe {
            let tid = libc::gettid();
            let now = libc::getpriority(libc::PRIO_PROCESS, tid as libc::id_t);
            libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, now + COMPUTE_NICENESS);
        }
    }
}

impl ComputePool {
    /// A pool of `threads` threads (0: one per core) admitting at most `capacity` jobs at once.
    ///
    /// # Errors
    /// When the threads cannot be started.
    pub fn new(threads: usize, capacity: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("csc3d-compute-{i}"))
            .start_handler(|_| lower_priority())
            .build()?;
        Ok(Self { pool, in_flight: Arc::new(AtomicUsize::new(0)), capacity: capacity.max(1) })
    }

    /// Number of compute threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Jobs queued or running now.
    pub fn in_flight(&self) -> usize {
        self.in_flight.load(Ordering::Acquire)
    }

    /// Runs `job` on the pool and awaits its result. The job may use rayon's parallel iterators:
    /// they run on this pool's threads.
    ///
    /// Dropping the returned future cancels `deadline`, so the job stops at its next check. A
    /// panic in the job is resumed here, in the awaiting task (where the service's catch-panic
    /// layer answers it as a 500).
    ///
    /// # Errors
    /// [`ComputeError::Busy`] at once when `capacity` jobs are already queued or running.
    pub async fn run<T, F>(&self, deadline: Deadline, job: F) -> Result<T, ComputeError>
    where
        F: FnOnce(&Deadline) -> T + Send + 'static,
        T: Send + 'static,
    {
        if self.in_flight.fetch_add(1, Ordering::AcqRel) >= self.capacity {
            self.in_flight.fetch_sub(1, Ordering::AcqRel);
            return Err(ComputeError::Busy);
        }
        let slot = Slot(Arc::clone(&self.in_flight));
        let (tx, rx) = oneshot::channel();
        let mut guard = CancelOnDrop(Some(deadline.clone()));
        self.pool.spawn(move || {
            let result = catch_unwind(AssertUnwindSafe(|| job(&deadline)));
            // Free the slot before the waiter learns the result, so its next job is admitted.
            drop(slot);
            let _ = tx.send(result);
        });
        let result = rx.await;
        guard.0 = None;
        match result {
            Ok(Ok(value)) => Ok(value),
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            Err(_) => Err(ComputeError::Dropped),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[tokio::test]
    async fn a_job_runs_off_the_calling_thread_and_returns_its_value() {
        let pool = ComputePool::new(2, 4).unwrap();
        let caller = std::thread::current().id();
        let (value, thread) =
            pool.run(Deadline::never(), move |_| (6 * 7, std::thread::current().id())).await.unwrap();
        assert_eq!(value, 42);
        assert_ne!(thread, caller);
        assert_eq!(pool.in_flight(), 0, "the slot is freed");
    }

    #[tokio::test]
    async fn past_capacity_a_job_is_refused_at_once() {
        let pool = Arc::new(ComputePool::new(1, 1).unwrap());
        let (release, wait) = std::sync::mpsc::channel::<()>();
        let busy = {
            let pool = Arc::clone(&pool);
            tokio::spawn(async move { pool.run(Deadline::never(), move |_| wait.recv().ok()).await })
        };
        while pool.in_flight() == 0 {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        assert_eq!(pool.run(Deadline::never(), |_| ()).await, Err(ComputeError::Busy));
        release.send(()).unwrap();
        assert_eq!(busy.await.unwrap(), Ok(Some(())));
        assert_eq!(pool.run(Deadline::never(), |_| 1).await, Ok(1), "admitted again once free");
    }

    #[tokio::test]
    async fn dropping_the_awaiting_future_cancels_the_job() {
        let pool = ComputePool::new(1, 2).unwrap();
        let (seen, saw) = std::sync::mpsc::channel::<bool>();
        let job = pool.run(Deadline::never(), move |d| {
            let started = std::time::Instant::now();
            while !d.expired() && started.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(1));
            }
            let _ = seen.send(d.expired());
        });
        assert!(tokio::time::timeout(Duration::from_millis(20), job).await.is_err(), "still running");
        let stopped = saw.recv_timeout(Duration::from_secs(5)).expect("the job ended");
        assert!(stopped, "it ended because its deadline was cancelled");
    }

    #[tokio::test]
    async fn a_panic_in_a_job_reaches_the_awaiting_task() {
        let pool = ComputePool::new(1, 1).unwrap();
        let task = tokio::spawn(async move { pool.run(Deadline::never(), |_| panic!("boom")).await });
        assert!(task.await.unwrap_err().is_panic());
    }
}
