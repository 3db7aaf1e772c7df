//! What the accept loop ([`crate::server`]) and the handlers ([`crate::api`]) share about the
//! process: whether it is ready for new requests, and how many are in flight. It sits below both,
//! so that neither reaches into the other.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// What the server and the handlers share about the process's state: readiness and the
/// requests in flight.
#[derive(Debug)]
pub struct Lifecycle {
    ready: AtomicBool,
    in_flight: AtomicUsize,
}

impl Default for Lifecycle {
    fn default() -> Self {
        Self { ready: AtomicBool::new(true), in_flight: AtomicUsize::new(0) }
    }
}

impl Lifecycle {
    /// False from the moment shutdown starts.
    pub fn ready(&self) -> bool {
        self.ready.load(Ordering::Relaxed)
    }

    /// Requests being handled now.
    pub fn in_flight(&self) -> usize {
        self.in_flight.load(Ordering::Relaxed)
    }

    /// Marks one request as started until the guard is dropped.
    pub fn request(self: &Arc<Self>) -> InFlight {
        self.in_flight.fetch_add(1, Ordering::Relaxed);
        InFlight(Arc::clone(self))
    }

    /// Turns readiness off for good: shutdown has started.
    pub fn stop_being_ready(&self) {
        self.ready.store(false, Ordering::Relaxed);
    }
}

/// One request in flight; counted until dropped.
#[derive(Debug)]
pub struct InFlight(Arc<Lifecycle>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.in_flight.fetch_sub(1, Ordering::Relaxed);
    }
}
