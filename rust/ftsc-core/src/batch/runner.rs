//! Running a batch: runs spread over threads with rayon, in blocks of
//! [`BLOCK`] side by side where the samples allow it, every failure caught and
//! marked so the batch goes on. Run `i` is bit-identical to a single
//! [`crate::simulate`] of its sampled scenario whatever the thread count, the
//! chunking or the block it ran in (docs/semantics.md §22).

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::batch::sampler::Sampler;
use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::simulation::block::{compatible, run_checked_block, BLOCK};
use crate::simulation::metrics::Metrics;
use crate::simulation::run::Run;
use crate::simulation::{simulate_opts, RunOptions};
use crate::stepping::MAX_THREADS;
use std::sync::atomic::{AtomicBool, Ordering};

/// Outcome of one run of a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    /// The run finished and its step resolves every fast mode of its scenario.
    Ok = 0,
    /// The sampled scenario is not valid (e.g. a gain drawn out of range).
    Invalid = 1,
    /// The run diverged.
    Diverged = 2,
    /// An internal error (a bug): reported, never propagated.
    Failed = 3,
    /// The run finished, but its step does not resolve a fast mode of its
    /// scenario (the message says which): its metrics are numerically doubtful.
    Unsound = 4,
}

impl Status {
    /// The name of each status, indexed by its `u8` value (the Python front's
    /// status strings).
    pub const NAMES: [&'static str; 5] = ["ok", "invalid", "diverged", "failed", "unsound"];
}

/// What a batch keeps of one run.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The sampled values, one per variation ([`Sampler::values`]; all NaN when
    /// the draw itself failed).
    pub values: Vec<f64>,
    /// How the run ended.
    pub status: Status,
    /// Why, for a status other than [`Status::Ok`]: the error's (or the panic's)
    /// text, or the step warning of an [`Status::Unsound`] run; empty for `Ok`.
    pub message: String,
    /// All NaN unless the run succeeded.
    pub metrics: Metrics,
    /// Recorded rows (row-major, `N_COLUMNS` wide), when trajectories are asked for.
    pub trajectory: Option<Vec<f64>>,
}

/// What to keep of each run's trajectory: every `every`-th recorded sample (the
/// others are never stored).
#[derive(Clone, Copy, Debug)]
pub struct TrajectorySpec {
    /// Thinning of the recorded rows (>= 1; [`crate::RunOptions::thin`]).
    pub every: u64,
}

fn nan_metrics() -> Metrics {
    let n = [f64::NAN; 6];
    Metrics { iae: n, ise: n, itae: n, final_error: n, overshoot: n, settling_time: n, effort: n, chattering: n }
}

fn failed(values: Vec<f64>, status: Status, message: String) -> RunOutcome {
    RunOutcome { values, status, message, metrics: nan_metrics(), trajectory: None }
}

fn panic_message(panic: Box<dyn std::any::Any + Send>) -> String {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    format!("internal error (please report): {what}")
}

/// The outcome of one simulation result.
fn outcome(values: Vec<f64>, result: Result<Run>, traj: Option<TrajectorySpec>) -> RunOutcome {
    match result {
        Ok(r) => {
            let (status, message) = match r.warning {
                Some(w) => (Status::Unsound, w),
                None => (Status::Ok, String::new()),
            };
            let trajectory = traj.map(|_| r.data);
            RunOutcome { values, status, message, metrics: r.metrics, trajectory }
        }
        Err(e @ Error::Diverged(_)) => failed(values, Status::Diverged, e.to_string()),
        Err(e) => failed(values, Status::Invalid, e.to_string()),
    }
}

/// Run `run` of a batch on its own: sample, simulate, and catch everything.
pub fn run_one(sampler: &Sampler, seed: u64, run: u64, traj: Option<TrajectorySpec>) -> RunOutcome {
    run_one_cancellable(sampler, seed, run, traj, None)
}

fn run_one_cancellable(
    sampler: &Sampler,
    seed: u64,
    run: u64,
    traj: Option<TrajectorySpec>,
    cancel: Option<&AtomicBool>,
) -> RunOutcome {
    let (values, sc) = sampler.sample(seed, run);
    let sc = match sc {
        Ok(sc) => sc,
        Err(e) => return failed(values, Status::Invalid, e.to_string()),
    };
    let opts = RunOptions { record: traj.is_some(), thin: traj.map_or(1, |t| t.every), cancel };
    match catch_unwind(AssertUnwindSafe(|| simulate_opts(&sc, &opts))) {
        Ok(result) => outcome(values, result, traj),
        Err(panic) => failed(values, Status::Failed, panic_message(panic)),
    }
}

/// Runs `start..start + BLOCK` side by side when all samples are valid and
/// compatible (the usual case: only values vary), else one by one. Either way the
/// outcomes are the same bits.
fn run_block(sampler: &Sampler, seed: u64, start: u64, cancel: Option<&AtomicBool>) -> Vec<RunOutcome> {
    let one = |i| run_one_cancellable(sampler, seed, i, None, cancel);
    let samples: Vec<(Vec<f64>, Result<Scenario>)> =
        (start..start + BLOCK as u64).map(|i| sampler.sample(seed, i)).collect();
    let scs: Option<Vec<&Scenario>> = samples.iter().map(|(_, sc)| sc.as_ref().ok()).collect();
    let scs = match scs {
        Some(scs) if scs.iter().all(|s| compatible(scs[0], s)) => scs,
        _ => return (start..start + BLOCK as u64).map(one).collect(),
    };
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| scs[k]);
    match catch_unwind(AssertUnwindSafe(|| run_checked_block(&refs, cancel))) {
        Ok(results) => samples
            .iter()
            .zip(results)
            .map(|((values, sc), r)| {
                let warning = sc.as_ref().ok().and_then(Scenario::step_warning);
                outcome(values.clone(), r.map(|run| Run { warning, ..run }), None)
            })
            .collect(),
        Err(_) => (start..start + BLOCK as u64).map(one).collect(),
    }
}

/// Runs `start..stop` on `threads` threads (0: all cores). Metrics-only runs go in
/// blocks of [`BLOCK`] (the remainder one by one). The outcomes come back in run
/// order, the same bits whatever the threads or the range boundaries.
pub fn run_range(
    sampler: &Sampler,
    seed: u64,
    start: u64,
    stop: u64,
    threads: usize,
    traj: Option<TrajectorySpec>,
) -> Result<Vec<RunOutcome>> {
    run_range_cancellable(sampler, seed, start, stop, threads, traj, None)
}

/// [`run_range`] that stops with [`Error::Cancelled`] soon after `cancel` is set
/// (runs in flight stop within a few thousand steps, none starts after).
pub fn run_range_cancellable(
    sampler: &Sampler,
    seed: u64,
    start: u64,
    stop: u64,
    threads: usize,
    traj: Option<TrajectorySpec>,
    cancel: Option<&AtomicBool>,
) -> Result<Vec<RunOutcome>> {
    use rayon::prelude::*;
    if stop < start {
        return Err(Error::config("runs", format!("{start}..{stop}"), "the run range must not be reversed"));
    }
    if threads > MAX_THREADS {
        // 4,096 threads took 14 s to start for one run
        return Err(Error::config("threads", threads, format!("must be at most {MAX_THREADS} (0: all cores)")));
    }
    let count = usize::try_from(stop - start).map_err(|_| Error::config("runs", stop - start, "too many runs"))?;
    let mut out: Vec<RunOutcome> = Vec::new();
    out.try_reserve_exact(count).map_err(|_| {
        Error::config("runs", count, "the outcomes of that many runs do not fit in memory; run fewer per chunk")
    })?;
    let stopped = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let recorded = |i: u64| {
        if stopped() {
            return failed(vec![], Status::Failed, String::new());
        }
        run_one_cancellable(sampler, seed, i, traj, cancel)
    };
    let block = |b: u64| {
        if stopped() {
            return vec![failed(vec![], Status::Failed, String::new()); BLOCK];
        }
        run_block(sampler, seed, start + b * BLOCK as u64, cancel)
    };
    let alone = |i: u64| run_one_cancellable(sampler, seed, i, None, cancel);
    let blocks = (stop - start) / BLOCK as u64;
    let tail = start + blocks * BLOCK as u64;
    if threads == 1 {
        // this thread, in run order: a pool of one would only start a thread
        // and hand it the same work (about 0.1 ms a chunk)
        if traj.is_some() {
            out.extend((start..stop).map(recorded));
        } else {
            out.extend((0..blocks).flat_map(block));
            out.extend((tail..stop).map(alone));
        }
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::config("threads", threads, format!("could not start the thread pool: {e}")))?;
        pool.install(|| {
            if traj.is_some() {
                out.par_extend((start..stop).into_par_iter().map(recorded));
            } else {
                out.par_extend((0..blocks).into_par_iter().flat_map_iter(block));
                out.par_extend((tail..stop).into_par_iter().map(alone));
            }
        });
    }
    if stopped() {
        return Err(Error::Cancelled { t: f64::NAN });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::distribution::Distribution;
    use crate::batch::sampler::Variation;
    use crate::simulation::simulate;

    fn mass_sampler(fraction: f64) -> Sampler {
        let mut base = Scenario::paper("case2-do").unwrap();
        base.simulation.duration = 0.2;
        Sampler::new(&base, vec![Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction } }])
            .unwrap()
    }

    fn bits(m: &Metrics) -> String {
        format!("{m:?}")
    }

    #[test]
    fn too_many_threads_and_values_of_another_length_are_refused() {
        let s = mass_sampler(0.2);
        let e = run_range(&s, 3, 0, 1, MAX_THREADS + 1, None).map(|_| ()).unwrap_err().to_string();
        assert!(e.starts_with("threads = 1025: must be at most 1024"), "{e}");
        let e = s.scenario(&[], None).map(|_| ()).unwrap_err().to_string();
        assert!(e.starts_with("values = [0 values]: must be one per variation (1)"), "{e}");
    }

    #[test]
    fn runs_are_identical_whatever_the_threads_and_chunks() {
        let s = mass_sampler(0.2);
        let one = run_range(&s, 3, 0, 12, 1, None).unwrap();
        let two = run_range(&s, 3, 0, 12, 2, None).unwrap();
        let mut chunks = run_range(&s, 3, 0, 5, 2, None).unwrap();
        chunks.extend(run_range(&s, 3, 5, 12, 1, None).unwrap());
        for k in 0..12 {
            assert_eq!(bits(&one[k].metrics), bits(&two[k].metrics));
            assert_eq!(bits(&one[k].metrics), bits(&chunks[k].metrics));
            assert_eq!(one[k].values, chunks[k].values);
            assert_eq!(one[k].status, Status::Ok);
        }
        // run i is a single simulation of its sampled scenario
        let (values, sc) = s.sample(3, 7);
        assert_eq!(values, one[7].values);
        let sc = sc.unwrap();
        assert_eq!(sc.plant.m, Some(values[0]));
        assert_eq!(sc.vehicle.m, 0.625, "the controller keeps the nominal model");
        assert_eq!(bits(&simulate(&sc).unwrap().metrics), bits(&one[7].metrics));
    }

    #[test]
    fn invalid_samples_and_divergence_are_marked_and_the_rest_complete() {
        let mut base = Scenario::paper("case1").unwrap();
        base.simulation.duration = 0.2;
        let vary = vec![
            // p drawn from {6, 7}: 6 is invalid
            Variation { path: "controller.position.p".into(), dist: Distribution::Choice { values: vec![6.0, 7.0] } },
            // a runaway attitude gain diverges
            Variation { path: "controller.attitude.kn".into(), dist: Distribution::Choice { values: vec![1.0, 1e6] } },
        ];
        let s = Sampler::new(&base, vary).unwrap();
        let out = run_range(&s, 0, 0, 40, 2, None).unwrap();
        let count = |st| out.iter().filter(|o| o.status == st).count();
        assert!(count(Status::Ok) > 0 && count(Status::Invalid) > 0 && count(Status::Diverged) > 0);
        for o in &out {
            match o.status {
                Status::Ok => assert!(o.values == [7.0, 1.0] && o.metrics.iae[0].is_finite()),
                Status::Invalid => {
                    assert_eq!(o.values[0], 6.0);
                    assert!(o.message.starts_with("controller.position.p = 6"), "{}", o.message);
                }
                Status::Diverged => assert!(o.values == [7.0, 1e6] && o.message.contains("diverged")),
                Status::Failed | Status::Unsound => panic!("{}", o.message),
            }
        }
    }

    #[test]
    fn coarse_steps_finish_as_unsound_with_their_reason() {
        let mut base = Scenario::paper("case1").unwrap();
        base.simulation.duration = 0.6;
        let vary =
            vec![Variation { path: "simulation.dt".into(), dist: Distribution::Choice { values: vec![1e-3, 0.03] } }];
        let s = Sampler::new(&base, vary).unwrap();
        let out = run_range(&s, 0, 0, 24, 1, None).unwrap();
        for o in &out {
            if o.values[0] == 0.03 {
                assert_eq!(o.status, Status::Unsound);
                assert!(o.message.contains("does not resolve the attitude command filter"), "{}", o.message);
                assert!(o.metrics.iae[0].is_finite());
            } else {
                assert_eq!((o.status, o.message.as_str()), (Status::Ok, ""));
            }
        }
        assert!(out.iter().any(|o| o.status == Status::Unsound) && out.iter().any(|o| o.status == Status::Ok));
    }

    #[test]
    fn a_cancelled_range_stops_at_once_and_says_so() {
        let s = mass_sampler(0.2);
        let cancel = AtomicBool::new(true);
        let t0 = std::time::Instant::now();
        let out = run_range_cancellable(&s, 0, 0, 64, 1, None, Some(&cancel));
        assert!(matches!(out, Err(Error::Cancelled { .. })), "{out:?}");
        assert!(t0.elapsed().as_secs_f64() < 5.0);
        // trajectories are thinned while they are recorded: every 3rd of 201 rows
        let traj = run_range(&s, 0, 0, 2, 1, Some(TrajectorySpec { every: 3 })).unwrap();
        let rows = traj[0].trajectory.as_ref().unwrap().len() / crate::simulation::run::N_COLUMNS;
        assert_eq!(rows, 200 / 3 + 1);
        // on one thread the range runs on the caller's, on more on a pool: the
        // same recorded bits, and a cancel stops either
        let pooled = run_range(&s, 0, 0, 2, 2, Some(TrajectorySpec { every: 3 })).unwrap();
        for (a, b) in traj.iter().zip(&pooled) {
            let bits = |o: &RunOutcome| o.trajectory.as_ref().unwrap().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(a), bits(b));
        }
        let out = run_range_cancellable(&s, 0, 0, 64, 2, None, Some(&cancel));
        assert!(matches!(out, Err(Error::Cancelled { .. })), "{out:?}");
    }
}
