//! Long work that Ctrl-C can stop: the work runs on another thread with the GIL
//! released while the calling thread waits for it, looking at Python's signals
//! every few tens of milliseconds. On `KeyboardInterrupt` (or any exception a
//! signal handler raises) a cancel flag tells the core to stop, the work ends
//! within a few thousand RK4 steps, and the exception propagates. A panic in the
//! work becomes an `ftsc.errors.FtscError`, never an abort.
//!
//! The work goes to threads kept between calls ([`interruptible`]): a
//! thread of its own per call cost about 90 µs (its creation, and its stack's
//! pages faulted in and zeroed again, which glibc hands back at its exit),
//! about 60 % of a 0.01 s run's time and 2 % of a 10 s run's (BENCHMARKS.md,
//! "What a call costs besides its steps"). A batch's chunk runs there too: on
//! that thread itself when it has one thread (a local batch's chunks do), on a
//! pool of its `threads` workers otherwise. A kept thread takes on its
//! caller's CPUs for each call, as a thread started by the caller would have
//! inherited them (Linux; `taskset` and `os.sched_setaffinity` pin a thread).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex, OnceLock};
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

/// Waits for `done` off the GIL, looking at Python's signals every [`POLL`]: the
/// exception a signal handler raised, or a `KeyboardInterrupt` if
/// [`cancel_running`] was called since `generation`; None once the work is done.
fn watch(py: Python<'_>, done: &Done, generation: u64) -> Option<PyErr> {
    loop {
        if py.detach(|| done.wait()) {
            return None;
        }
        match py.check_signals() {
            Err(signal) => return Some(signal),
            Ok(()) if GENERATION.load(Ordering::SeqCst) != generation => {
                return Some(pyo3::exceptions::PyKeyboardInterrupt::new_err(
                    "stopped: the batch it belongs to was interrupted",
                ))
            }
            Ok(()) => {}
        }
    }
}

/// The work's value, or the exception that stopped it, or its panic as an
/// `FtscError`.
fn outcome<T>(stopped: Option<PyErr>, out: Option<std::thread::Result<T>>) -> PyResult<T> {
    if let Some(err) = stopped {
        return Err(err);
    }
    match out {
        Some(Ok(out)) => Ok(out),
        Some(Err(panic)) => Err(FtscError::new_err(panic_text(panic))),
        None => Err(FtscError::new_err("internal error (please report): the work ended without a result")),
    }
}

/// A job for a kept thread, and what it sets once it has finished and is back
/// among the idle threads.
type Job = (Box<dyn FnOnce() + Send>, Arc<Done>);

/// The idle kept threads (the sending ends of their queues), and the process
/// they were started in: a process forked from this one has none of them.
static IDLE: Mutex<(u32, Vec<mpsc::Sender<Job>>)> = Mutex::new((0, Vec::new()));

/// Idle threads kept at most: one per core. A thread that finishes a job when
/// as many are idle ends.
fn max_idle() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(2, |n| n.get()))
}

/// An idle kept thread of this process, if there is one.
fn idle_thread() -> Option<mpsc::Sender<Job>> {
    let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
    let pid = std::process::id();
    if idle.0 != pid {
        // none started yet, or a forked parent's, whose threads are not in
        // this process: forgotten, as dropping them would take locks they held
        std::mem::forget(std::mem::take(&mut idle.1));
        idle.0 = pid;
    }
    idle.1.pop()
}

/// A kept thread: runs the jobs it is sent, and offers itself again after each.
fn kept_thread(jobs: mpsc::Receiver<Job>, me: mpsc::Sender<Job>) {
    let pid = std::process::id();
    while let Ok((job, done)) = jobs.recv() {
        job();
        let wanted = {
            let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
            let wanted = idle.0 == pid && idle.1.len() < max_idle();
            if wanted {
                idle.1.push(me.clone());
            }
            wanted
        };
        // back among the idle before the caller returns, so that a run that
        // follows finds it
        done.set();
        if !wanted {
            return;
        }
    }
}

/// Hands `job` to an idle kept thread, or to a new one.
fn submit(job: Job) -> PyResult<()> {
    let job = match idle_thread() {
        Some(thread) => match thread.send(job) {
            Ok(()) => return Ok(()),
            Err(mpsc::SendError(job)) => job,
        },
        None => job,
    };
    let (send, jobs) = mpsc::channel();
    let me = send.clone();
    std::thread::Builder::new()
        .name("ftsc-run".into())
        .spawn(move || kept_thread(jobs, me))
        .map_err(|e| FtscError::new_err(format!("cannot start a thread for the work: {e}")))?;
    // the new thread holds its queue's receiving end until its first job
    send.send(job).map_err(|_| FtscError::new_err("internal error (please report): a new thread took no job"))
}

/// Runs `work(cancel)` off the GIL on a thread kept between calls (the
/// module's docs say why), interruptible by Python signals: a thread of its
/// own where none is idle, so no call waits for another.
/// The work owns what it uses, since a kept thread outlives the call.
pub(crate) fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send + 'static,
) -> PyResult<T> {
    let cancel = Arc::new(AtomicBool::new(false));
    let generation = GENERATION.load(Ordering::SeqCst);
    let done = Arc::new(Done { flag: Mutex::new(false), changed: Condvar::new() });
    let slot = Arc::new(Mutex::new(None));
    let cpus = cpus::of_this_thread();
    let job = {
        let (cancel, slot) = (cancel.clone(), slot.clone());
        Box::new(move || {
            cpus::take(cpus);
            let out = catch_unwind(AssertUnwindSafe(|| work(&cancel)));
            *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(out);
        })
    };
    submit((job, done.clone()))?;
    let stopped = watch(py, &done, generation);
    if stopped.is_some() {
        cancel.store(true, Ordering::Relaxed);
        // the core stops within a few thousand steps; wait for it off the GIL,
        // so that no run goes on after the exception
        py.detach(|| while !done.wait() {});
    }
    let out = slot.lock().unwrap_or_else(|e| e.into_inner()).take();
    outcome(stopped, out)
}

/// The CPUs a thread may run on. A kept thread runs each call's work on its
/// caller's, so that a caller pinned to some CPUs (or one whose pin changed
/// since the thread was started) has its work run there, as it would on a
/// thread started for the call.
#[cfg(target_os = "linux")]
mod cpus {
    use std::mem::size_of;

    pub(super) type Cpus = Option<libc::cpu_set_t>;

    /// The calling thread's CPUs (None where the kernel's set is larger than
    /// `cpu_set_t`'s 1,024 CPUs: then nothing is changed).
    pub(super) fn of_this_thread() -> Cpus {
        // SAFETY: a zeroed cpu_set_t is valid, and the kernel writes at most
        // the size given
        let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
        let ok = unsafe { libc::sched_getaffinity(0, size_of::<libc::cpu_set_t>(), &mut set) } == 0;
        ok.then_some(set)
    }

    /// This thread on `cpus`: a system call to read its own, and one more
    /// only where they differ (about a microsecond in all).
    pub(super) fn take(cpus: Cpus) {
        let Some(set) = cpus else { return };
        // SAFETY: both are valid sets
        if of_this_thread().is_some_and(|c| unsafe { libc::CPU_EQUAL(&c, &set) }) {
            return;
        }
        // SAFETY: as above; a failure (CPUs taken offline since) leaves this
        // thread where it was
        unsafe { libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) };
    }
}

/// Elsewhere a call's work runs where the OS puts the kept thread.
#[cfg(not(target_os = "linux"))]
mod cpus {
    pub(super) struct Cpus;

    pub(super) fn of_this_thread() -> Cpus {
        Cpus
    }

    pub(super) fn take(_: Cpus) {}
}
