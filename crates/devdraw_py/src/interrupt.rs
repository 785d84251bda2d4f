//! Ctrl-C for long core calls that run with the GIL released.
use pyo3::prelude::*;
use std::time::{Duration, Instant};

/// Ctrl-C seen from a long call running without the GIL: [`Interrupt::pending`] runs Python's
/// signal handlers (at most every 50 ms, and only on the main thread, where they run at all)
/// and remembers the exception one of them raised, for [`Interrupt::raise`] after the call.
pub struct Interrupt {
    last: Instant,
    error: Option<PyErr>,
}

impl Interrupt {
    /// No interrupt seen yet.
    pub fn new() -> Self {
        Interrupt {
            last: Instant::now(),
            error: None,
        }
    }

    /// Whether Ctrl-C (or another signal whose handler raised) arrived; cheap to call often.
    pub fn pending(&mut self) -> bool {
        if self.error.is_none() && self.last.elapsed() >= Duration::from_millis(50) {
            self.last = Instant::now();
            self.error = Python::attach(|py| py.check_signals().err());
        }
        self.error.is_some()
    }

    /// The exception a signal handler raised, if any.
    pub fn raise(self) -> PyResult<()> {
        self.error.map_or(Ok(()), Err)
    }
}

impl Default for Interrupt {
    fn default() -> Self {
        Self::new()
    }
}
