//! A connection's own wake-ups, answered where they happen.
//!
//! hyper wakes a connection's task from inside that task's poll: its request-body channel wakes
//! the dispatcher each time the handler takes a chunk (`hyper::body::chan`), so a plan request
//! wakes its own connection once or twice while it is being answered. tokio treats a task that
//! woke itself while running as one that yielded: after the poll it goes to the back of the run
//! queue, a parked worker is woken to steal it (a `futex` call on the answering thread, and the
//! other worker's wake-up, search and sleep on the other core), and the connection is then polled
//! again for nothing. [`SelfWakes`] polls the connection again at once instead, up to
//! [`REPOLLS`] times a poll, and hands any further wake-up to tokio as before, so hyper's own
//! fairness (it yields after 16 rounds of work) still reaches the scheduler.
//!
//! Wake-ups from elsewhere (the I/O driver, another thread) are passed on to the task at once,
//! unless they come while the connection is being polled: then they count as its own, and the
//! poll that is running looks again. The two flags are written and read in sequentially
//! consistent order, so of a wake-up and the end of a poll at least one sees the other: no wake-up
//! is lost.

use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering::SeqCst};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Wake, Waker};

/// Extra polls a wake-up from inside a poll can cause before it goes to the scheduler.
pub const REPOLLS: usize = 2;

/// `inner`, with its own wake-ups answered by polling it again at once (the module's text).
pub struct SelfWakes<F> {
    inner: Pin<Box<F>>,
    relay: Arc<Relay>,
    waker: Waker,
}

/// The waker `inner` is polled with: it passes wake-ups on to the task's own waker, except while
/// the task is polling `inner`.
struct Relay {
    polling: AtomicBool,
    woken: AtomicBool,
    task: Mutex<Option<Waker>>,
}

impl Wake for Relay {
    fn wake(self: Arc<Self>) {
        self.wake_by_ref();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.woken.store(true, SeqCst);
        if !self.polling.load(SeqCst) {
            let task = self.task.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
            if let Some(task) = task {
                task.wake();
            }
        }
    }
}

impl<F> SelfWakes<F> {
    /// `inner`, boxed once for the connection's life.
    pub fn new(inner: F) -> Self {
        let relay = Arc::new(Relay {
            polling: AtomicBool::new(false),
            woken: AtomicBool::new(false),
            task: Mutex::new(None),
        });
        let waker = Waker::from(Arc::clone(&relay));
        Self { inner: Box::pin(inner), relay, waker }
    }

    /// The wrapped future.
    pub fn inner(&mut self) -> Pin<&mut F> {
        self.inner.as_mut()
    }
}

impl<F: Future> Future for SelfWakes<F> {
    type Output = F::Output;

    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<F::Output> {
        let this = &mut *self;
        {
            let mut task = this.relay.task.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if !task.as_ref().is_some_and(|w| w.will_wake(cx.waker())) {
                *task = Some(cx.waker().clone());
            }
        }
        let mut inner_cx = Context::from_waker(&this.waker);
        for _ in 0..=REPOLLS {
            this.relay.woken.store(false, SeqCst);
            this.relay.polling.store(true, SeqCst);
            let polled = this.inner.as_mut().poll(&mut inner_cx);
            this.relay.polling.store(false, SeqCst);
            if polled.is_ready() {
                return polled;
            }
            if !this.relay.woken.load(SeqCst) {
                return Poll::Pending;
            }
        }
        // Woken on every round: the scheduler decides when it runs again.
        cx.waker().wake_by_ref();
        Poll::Pending
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    /// Counts the wake-ups that reach the task.
    struct Count(AtomicUsize);

    impl Wake for Count {
        fn wake(self: Arc<Self>) {
            self.0.fetch_add(1, SeqCst);
        }
    }

    /// Wakes itself on its first `own` polls, then is ready; remembers its last waker.
    struct Wakes {
        own: usize,
        polls: usize,
        waker: Option<Waker>,
    }

    impl Future for Wakes {
        type Output = usize;

        fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<usize> {
            self.polls += 1;
            self.waker = Some(cx.waker().clone());
            if self.polls <= self.own {
                cx.waker().wake_by_ref();
                Poll::Pending
            } else {
                Poll::Ready(self.polls)
            }
        }
    }

    fn task() -> (Arc<Count>, Waker) {
        let count = Arc::new(Count(AtomicUsize::new(0)));
        let waker = Waker::from(Arc::clone(&count));
        (count, waker)
    }

    #[test]
    fn own_wake_ups_are_polled_again_at_once() {
        let (count, waker) = task();
        let mut cx = Context::from_waker(&waker);
        let mut future = SelfWakes::new(Wakes { own: REPOLLS, polls: 0, waker: None });
        assert_eq!(Pin::new(&mut future).poll(&mut cx), Poll::Ready(REPOLLS + 1));
        assert_eq!(count.0.load(SeqCst), 0, "no wake-up reached the task");
    }

    #[test]
    fn past_the_repolls_the_wake_up_goes_to_the_scheduler() {
        let (count, waker) = task();
        let mut cx = Context::from_waker(&waker);
        let mut future = SelfWakes::new(Wakes { own: REPOLLS + 1, polls: 0, waker: None });
        assert_eq!(Pin::new(&mut future).poll(&mut cx), Poll::Pending);
        assert_eq!(count.0.load(SeqCst), 1, "the task was woken once");
        assert_eq!(future.inner().polls, REPOLLS + 1);
    }

    #[test]
    fn a_wake_up_after_the_poll_reaches_the_task() {
        let (count, waker) = task();
        let mut cx = Context::from_waker(&waker);
        let mut future = SelfWakes::new(Wakes { own: REPOLLS + 1, polls: 0, waker: None });
        let _ = Pin::new(&mut future).poll(&mut cx);
        let before = count.0.load(SeqCst);
        let stored = future.inner().waker.clone().expect("polled");
        std::thread::spawn(move || stored.wake()).join().unwrap();
        assert_eq!(count.0.load(SeqCst), before + 1, "a later wake-up, from another thread, is passed on");
    }
}
