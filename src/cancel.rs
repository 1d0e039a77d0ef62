//! Cancellation: Ctrl-C / SIGTERM set one process-wide flag that the frame driver checks
//! before every frame and the integrators check every few panels or sample batches, so a
//! command stops within a fraction of a second whatever a frame costs. A value computed while
//! the flag was set may be cut short: callers discard it (they check [`requested`] after
//! computing, and stop).

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Whether a stop was requested (a signal arrived).
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Ask everything to stop (the signal handler).
pub fn request() {
    REQUESTED.store(true, Ordering::Relaxed);
}

/// A command stopped by Ctrl-C / SIGTERM before finishing (exit 3).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);
