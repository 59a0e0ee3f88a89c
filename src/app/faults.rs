//! Worker faults: a panic in a worker is caught and becomes an error the
//! panel shows, so the UI thread and the user's work survive it; the
//! worker goes on with the next request. Tests inject panics through a
//! worker's [`FaultInjector`] to check that.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

/// Runs `work`, turning a panic into `Err` with its message. `work` is
/// asserted unwind-safe: the callers drop whatever it was building and
/// start over from the next request.
pub fn caught<R>(work: impl FnOnce() -> R) -> Result<R, String> {
    catch_unwind(AssertUnwindSafe(work)).map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_owned())
    })
}

/// Makes a worker panic on its next jobs (for tests; zero costs one
/// atomic load a job).
#[derive(Clone, Debug, Default)]
pub struct FaultInjector(Arc<AtomicU32>);

impl FaultInjector {
    /// The next `count` jobs panic.
    pub fn panic_next(&self, count: u32) {
        self.0.store(count, Ordering::SeqCst);
    }

    /// Panics if a fault is pending (called by the worker inside
    /// [`caught`]).
    pub fn check(&self, worker: &str) {
        let pending = self
            .0
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
            .is_ok();
        if pending {
            panic!("injected fault in the {worker} worker");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_its_message_and_injected_faults_run_out() {
        assert_eq!(caught(|| 7), Ok(7));
        assert_eq!(caught(|| panic!("boom {}", 1)), Err::<(), _>("boom 1".to_owned()));
        let faults = FaultInjector::default();
        faults.panic_next(2);
        let err = caught(|| faults.check("test")).unwrap_err();
        assert!(err.contains("injected fault in the test worker"), "{err}");
        assert!(caught(|| faults.check("test")).is_err());
        assert!(caught(|| faults.check("test")).is_ok());
    }
}
