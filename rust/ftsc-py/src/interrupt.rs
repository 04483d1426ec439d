//! Long work that Ctrl-C can stop: the work runs on its own thread with the GIL
//! released while the calling thread waits for it, looking at Python's signals
//! every few tens of milliseconds. On `KeyboardInterrupt` (or any exception a
//! signal handler raises) a cancel flag tells the core to stop, the work ends
//! within a few thousand RK4 steps, and the exception propagates. A panic in the
//! work becomes an `ftsc.errors.FtscError`, never an abort.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use pyo3::prelude::*;

pyo3::import_exception!(ftsc.errors, FtscError);

/// How often the waiting thread looks at the signals.
const POLL: Duration = Duration::from_millis(20);

/// Bumped by [`cancel_running`]: every call running when it changes stops. (Only
/// the main thread sees Python's signals; calls on other threads — a Monte Carlo
/// batch's local workers — are stopped through this.)
static GENERATION: AtomicU64 = AtomicU64::new(0);

/// Stops every interruptible call running now, on any thread; they raise
/// `KeyboardInterrupt`. Calls started later are not affected.
pub(crate) fn cancel_running() {
    GENERATION.fetch_add(1, Ordering::SeqCst);
}

/// Set when the work has finished.
struct Done {
    flag: Mutex<bool>,
    changed: Condvar,
}

impl Done {
    fn set(&self) {
        *self.flag.lock().unwrap_or_else(|e| e.into_inner()) = true;
        self.changed.notify_all();
    }

    /// Waits up to [`POLL`]; whether the work is done.
    fn wait(&self) -> bool {
        let guard = self.flag.lock().unwrap_or_else(|e| e.into_inner());
        let (guard, _) = self.changed.wait_timeout_while(guard, POLL, |done| !*done).unwrap_or_else(|e| e.into_inner());
        *guard
    }
}

/// The text of a caught panic.
pub(crate) fn panic_text(panic: Box<dyn std::any::Any + Send>) -> String {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    format!("internal error (please report): {what}")
}

/// Runs `work(cancel)` off the GIL, interruptible by Python signals.
pub(crate) fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let generation = GENERATION.load(Ordering::SeqCst);
    let done = Done { flag: Mutex::new(false), changed: Condvar::new() };
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = catch_unwind(AssertUnwindSafe(|| work(&cancel)));
            done.set();
            out
        });
        loop {
            if py.detach(|| done.wait()) {
                break;
            }
            let stop = match py.check_signals() {
                Err(signal) => Some(signal),
                Ok(()) if GENERATION.load(Ordering::SeqCst) != generation => Some(
                    pyo3::exceptions::PyKeyboardInterrupt::new_err("stopped: the batch it belongs to was interrupted"),
                ),
                Ok(()) => None,
            };
            if let Some(err) = stop {
                cancel.store(true, Ordering::Relaxed);
                // the core stops within a few thousand steps; wait for it off the GIL
                let _ = py.detach(|| worker.join());
                return Err(err);
            }
        }
        match worker.join() {
            Ok(Ok(out)) => Ok(out),
            Ok(Err(panic)) | Err(panic) => Err(FtscError::new_err(panic_text(panic))),
        }
    })
}
