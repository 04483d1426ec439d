//! Monte Carlo batches: scenario fields drawn from distributions, runs spread over
//! threads with rayon.
//!
//! Run `i` draws its values from the counter-based generator keyed by
//! `(seed, i, field)` ([`crate::rng`]), so a batch is bit-identical whatever the
//! thread count or the chunking, and run `i` is bit-identical to a single
//! [`crate::simulate`] of its sampled scenario. A run whose sample is invalid or
//! that diverges is marked and the batch goes on.

use std::panic::{catch_unwind, AssertUnwindSafe};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::closed_loop::{compatible, simulate_block, simulate_with, Run, BLOCK, N_COLUMNS};
use crate::error::{Error, Result};
use crate::math;
use crate::metrics::Metrics;
use crate::rng;
use crate::scenario::{PlantSpec, Scenario};

/// How one scenario field is drawn.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(tag = "dist", rename_all = "lowercase", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[low, high)`.
    Uniform { low: f64, high: f64 },
    /// Normal, optionally truncated to `[low, high]` (by rejection).
    Normal {
        mean: f64,
        sd: f64,
        #[serde(default)]
        low: Option<f64>,
        #[serde(default)]
        high: Option<f64>,
    },
    /// Uniform on `nominal · [1 − fraction, 1 + fraction)`.
    Relative { fraction: f64 },
    /// One of `values`, each equally likely.
    Choice { values: Vec<f64> },
}

impl std::fmt::Display for Distribution {
    /// The form the scenario files use: `uniform(1, 2)`, `normal(0, 1, low=0)`,
    /// `relative(0.2)`, `choice([5, 7, 9])`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Distribution::Uniform { low, high } => write!(f, "uniform({low}, {high})"),
            Distribution::Normal { mean, sd, low, high } => {
                write!(f, "normal({mean}, {sd}")?;
                if let Some(lo) = low {
                    write!(f, ", low={lo}")?;
                }
                if let Some(hi) = high {
                    write!(f, ", high={hi}")?;
                }
                write!(f, ")")
            }
            Distribution::Relative { fraction } => write!(f, "relative({fraction})"),
            Distribution::Choice { values } => {
                let items: Vec<String> = values.iter().map(f64::to_string).collect();
                write!(f, "choice([{}])", items.join(", "))
            }
        }
    }
}

/// A field path (`"plant.m"`, `"disturbance.0.amplitude"`, `"initial.position.2"`)
/// and its distribution.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    pub path: String,
    pub dist: Distribution,
}

/// Outcome of one run of a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    Ok = 0,
    /// The sampled scenario is not valid (e.g. a gain drawn out of range).
    Invalid = 1,
    /// The run diverged.
    Diverged = 2,
    /// An internal error (a bug): reported, never propagated.
    Failed = 3,
}

impl Status {
    pub const NAMES: [&'static str; 4] = ["ok", "invalid", "diverged", "failed"];
}

#[derive(Clone, Debug)]
pub struct RunOutcome {
    pub values: Vec<f64>,
    pub status: Status,
    pub message: String,
    /// All NaN unless the run succeeded.
    pub metrics: Metrics,
    /// Recorded rows (row-major, `N_COLUMNS` wide), when trajectories are asked for.
    pub trajectory: Option<Vec<f64>>,
}

/// Draws scenarios from a base scenario and a list of variations.
#[derive(Clone, Debug)]
pub struct Sampler {
    base: Value,
    vary: Vec<Prepared>,
}

#[derive(Clone, Debug)]
struct Prepared {
    path: Vec<String>,
    dist: Distribution,
    nominal: f64,
    integer: bool,
}

fn lookup<'a>(v: &'a Value, path: &[String]) -> Option<&'a Value> {
    path.iter().try_fold(v, |node, part| match node {
        Value::Object(map) => map.get(part),
        Value::Array(items) => part.parse::<usize>().ok().and_then(|k| items.get(k)),
        _ => None,
    })
}

fn lookup_mut<'a>(v: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let (last, parents) = path.split_last()?;
    let mut node = v;
    for part in parents {
        node = match node {
            Value::Object(map) => map.get_mut(part)?,
            Value::Array(items) => items.get_mut(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    match node {
        // `[plant]` overrides may be absent from the base: create them
        Value::Object(map) => Some(map.entry(last.clone()).or_insert(Value::Null)),
        Value::Array(items) => items.get_mut(last.parse::<usize>().ok()?),
        _ => None,
    }
}

fn check_dist(path: &str, d: &Distribution) -> Result<()> {
    let field = format!("montecarlo.vary.{path}");
    let bad = |what: String| Err(Error::Config { path: field.clone(), value: d.to_string(), allowed: what });
    match d {
        Distribution::Uniform { low, high } => {
            if !(low.is_finite() && high.is_finite() && low < high) {
                return bad("uniform(low, high) needs finite low < high".into());
            }
        }
        Distribution::Normal { mean, sd, low, high } => {
            if !(mean.is_finite() && sd.is_finite() && *sd > 0.0) {
                return bad("normal(mean, sd) needs a finite mean and sd > 0".into());
            }
            let (lo, hi) = (low.unwrap_or(f64::NEG_INFINITY), high.unwrap_or(f64::INFINITY));
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return bad("the truncation bounds need low < high".into());
            }
        }
        Distribution::Relative { fraction } => {
            if !(fraction.is_finite() && *fraction >= 0.0 && *fraction < 1.0) {
                return bad("relative(fraction) needs 0 <= fraction < 1".into());
            }
        }
        Distribution::Choice { values } => {
            if values.is_empty() || !values.iter().all(|v| v.is_finite()) {
                return bad("choice([...]) needs at least one value, all finite".into());
            }
        }
    }
    Ok(())
}

impl Sampler {
    pub fn new(base: &Scenario, vary: Vec<Variation>) -> Result<Self> {
        base.validate()?;
        let value = serde_json::to_value(base).expect("a scenario always serialises");
        let mut prepared = Vec::with_capacity(vary.len());
        for v in vary {
            check_dist(&v.path, &v.dist)?;
            let path: Vec<String> = v.path.split('.').map(str::to_string).collect();
            let found = lookup(&value, &path).cloned().or_else(|| {
                // an absent plant override: its nominal value is the model's
                match path.as_slice() {
                    [plant, key] if plant == "plant" && PlantSpec::OVERRIDES.contains(&key.as_str()) => {
                        lookup(&value, &["vehicle".to_string(), key.clone()]).cloned()
                    }
                    _ => None,
                }
            });
            let nominal = match found.as_ref().and_then(Value::as_f64) {
                Some(x) => x,
                None => {
                    return Err(Error::config(
                        format!("montecarlo.vary.{}", v.path),
                        found.map(|f| f.to_string()).unwrap_or_else(|| "(missing)".into()),
                        "is not a numeric field of the scenario",
                    ))
                }
            };
            let integer = found.as_ref().is_some_and(|f| f.is_u64() && (v.path.ends_with("record_every") || v.path == "simulation.seed"));
            prepared.push(Prepared { path, dist: v.dist, nominal, integer });
        }
        Ok(Self { base: value, vary: prepared })
    }

    pub fn len(&self) -> usize {
        self.vary.len()
    }

    pub fn is_empty(&self) -> bool {
        self.vary.is_empty()
    }

    /// The values run `run` draws, one per variation.
    pub fn values(&self, seed: u64, run: u64) -> Result<Vec<f64>> {
        self.vary.iter().enumerate().map(|(j, v)| draw(&v.dist, v.nominal, seed, run, j as u64, &v.path)).collect()
    }

    /// Whether `simulation.seed` is one of the varied fields (then it is not derived).
    fn varies_seed(&self) -> bool {
        self.vary.iter().any(|v| v.path == ["simulation", "seed"])
    }

    /// The base scenario with `values` set at the variation paths, validated.
    /// Unless `simulation.seed` is varied, run `run` of a batch under `seed` gets
    /// its own `simulation.seed` (turbulence, random disturbances, sensor noise):
    /// [`run_seed`].
    pub fn scenario(&self, values: &[f64], seeded: Option<(u64, u64)>) -> Result<Scenario> {
        let mut doc = self.base.clone();
        if let (Some((seed, run)), false) = (seeded, self.varies_seed()) {
            doc["simulation"]["seed"] = Value::from(run_seed(seed, run));
        }
        for (v, &x) in self.vary.iter().zip(values) {
            let path = v.path.join(".");
            let slot = lookup_mut(&mut doc, &v.path)
                .ok_or_else(|| Error::config(format!("montecarlo.vary.{path}"), x, "is not a field of the scenario"))?;
            *slot = if v.integer {
                let least = if path == "simulation.seed" { 0.0 } else { 1.0 };
                if x.fract() != 0.0 || x < least {
                    return Err(Error::config(path, x, format!("must be an integer >= {least}")));
                }
                Value::from(x as u64)
            } else {
                serde_json::Number::from_f64(x).map(Value::Number).ok_or_else(|| Error::config(&path, x, "must be a finite number"))?
            };
        }
        let sc: Scenario = serde_json::from_value(doc).map_err(|e| Error::Parse { path: String::new(), message: e.to_string() })?;
        sc.validate()?;
        Ok(sc)
    }

    /// Run `run`'s values and scenario.
    pub fn sample(&self, seed: u64, run: u64) -> (Vec<f64>, Result<Scenario>) {
        match self.values(seed, run) {
            Ok(values) => {
                let sc = self.scenario(&values, Some((seed, run)));
                (values, sc)
            }
            Err(e) => (vec![f64::NAN; self.len()], Err(e)),
        }
    }
}

/// `simulation.seed` of run `run` of a batch under `seed`: 53 random bits, so that
/// it is exact in TOML, JSON and Python floats.
pub fn run_seed(seed: u64, run: u64) -> u64 {
    rng::bits(seed, run, u64::MAX, 0) >> 11
}

/// Truncated normals are drawn by rejection; past this many tries the bounds are
/// too far in the tail and the run is marked invalid.
const MAX_REJECTIONS: u64 = 10_000;

fn draw(d: &Distribution, nominal: f64, seed: u64, run: u64, stream: u64, path: &[String]) -> Result<f64> {
    let u = |k: u64| rng::uniform(seed, run, stream, k);
    Ok(match d {
        Distribution::Uniform { low, high } => low + (high - low) * u(0),
        Distribution::Relative { fraction } => nominal * (1.0 + fraction * (2.0 * u(0) - 1.0)),
        Distribution::Choice { values } => {
            let k = ((u(0) * values.len() as f64) as usize).min(values.len() - 1);
            values[k]
        }
        Distribution::Normal { mean, sd, low, high } => {
            let (lo, hi) = (low.unwrap_or(f64::NEG_INFINITY), high.unwrap_or(f64::INFINITY));
            for attempt in 0..MAX_REJECTIONS {
                // Box–Muller on two fresh uniforms; 1 − u is in (0, 1], so ln is finite
                let (u1, u2) = (1.0 - u(2 * attempt), u(2 * attempt + 1));
                let z = math::sqrt(-2.0 * math::ln(u1)) * math::cos(2.0 * std::f64::consts::PI * u2);
                let x = mean + sd * z;
                if x >= lo && x <= hi {
                    return Ok(x);
                }
            }
            return Err(Error::config(
                format!("montecarlo.vary.{}", path.join(".")),
                format!("normal({mean}, {sd}) truncated to [{lo}, {hi}]"),
                format!("no draw fell inside the bounds in {MAX_REJECTIONS} tries"),
            ));
        }
    })
}

/// What to keep of each run's trajectory: every `every`-th recorded sample.
#[derive(Clone, Copy, Debug)]
pub struct TrajectorySpec {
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
            let trajectory = traj.map(|t| {
                r.data
                    .chunks_exact(N_COLUMNS)
                    .step_by(t.every as usize)
                    .flatten()
                    .copied()
                    .collect::<Vec<f64>>()
            });
            RunOutcome { values, status: Status::Ok, message: String::new(), metrics: r.metrics, trajectory }
        }
        Err(e @ Error::Diverged(_)) => failed(values, Status::Diverged, e.to_string()),
        Err(e) => failed(values, Status::Invalid, e.to_string()),
    }
}

/// Run `run` of a batch on its own: sample, simulate, and catch everything.
pub fn run_one(sampler: &Sampler, seed: u64, run: u64, traj: Option<TrajectorySpec>) -> RunOutcome {
    let (values, sc) = sampler.sample(seed, run);
    let sc = match sc {
        Ok(sc) => sc,
        Err(e) => return failed(values, Status::Invalid, e.to_string()),
    };
    match catch_unwind(AssertUnwindSafe(|| simulate_with(&sc, traj.is_some()))) {
        Ok(result) => outcome(values, result, traj),
        Err(panic) => failed(values, Status::Failed, panic_message(panic)),
    }
}

/// Runs `start..start + BLOCK` side by side when all samples are valid and
/// compatible (the usual case: only values vary), else one by one. Either way the
/// outcomes are the same bits.
fn run_block(sampler: &Sampler, seed: u64, start: u64) -> Vec<RunOutcome> {
    let samples: Vec<(Vec<f64>, Result<Scenario>)> = (start..start + BLOCK as u64).map(|i| sampler.sample(seed, i)).collect();
    let scs: Option<Vec<&Scenario>> = samples.iter().map(|(_, sc)| sc.as_ref().ok()).collect();
    let scs = match scs {
        Some(scs) if scs.iter().all(|s| compatible(scs[0], s)) => scs,
        _ => return (start..start + BLOCK as u64).map(|i| run_one(sampler, seed, i, None)).collect(),
    };
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| scs[k]);
    match catch_unwind(AssertUnwindSafe(|| simulate_block(&refs))) {
        Ok(results) => samples.into_iter().zip(results).map(|((values, _), r)| outcome(values, r, None)).collect(),
        Err(_) => (start..start + BLOCK as u64).map(|i| run_one(sampler, seed, i, None)).collect(),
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
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::config("threads", threads, format!("could not start the thread pool: {e}")))?;
    if traj.is_some() {
        return Ok(pool.install(|| (start..stop).into_par_iter().map(|i| run_one(sampler, seed, i, traj)).collect()));
    }
    let blocks = (stop - start) / BLOCK as u64;
    let tail = start + blocks * BLOCK as u64;
    Ok(pool.install(|| {
        let mut out: Vec<RunOutcome> =
            (0..blocks).into_par_iter().flat_map_iter(|b| run_block(sampler, seed, start + b * BLOCK as u64)).collect();
        out.extend((tail..stop).into_par_iter().map(|i| run_one(sampler, seed, i, None)).collect::<Vec<_>>());
        out
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::simulate;

    fn mass_sampler(fraction: f64) -> Sampler {
        let base = Scenario::paper("case2-do").unwrap();
        Sampler::new(&base, vec![Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction } }]).unwrap()
    }

    fn bits(m: &Metrics) -> String {
        format!("{m:?}")
    }

    #[test]
    fn runs_are_identical_whatever_the_threads_and_chunks() {
        let mut s = mass_sampler(0.2);
        s.base["simulation"]["duration"] = Value::from(0.2);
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
    fn distributions_have_their_moments() {
        let base = Scenario::default();
        let vary = vec![
            Variation { path: "controller.position.alpha".into(), dist: Distribution::Uniform { low: 1.0, high: 3.0 } },
            Variation { path: "disturbance".into(), dist: Distribution::Uniform { low: 1.0, high: 3.0 } },
        ];
        assert!(Sampler::new(&base, vary).is_err(), "a table is not numeric");
        let vary = vec![
            Variation { path: "controller.position.alpha".into(), dist: Distribution::Uniform { low: 1.0, high: 3.0 } },
            Variation { path: "reference.yaw".into(), dist: Distribution::Normal { mean: 0.5, sd: 0.1, low: None, high: None } },
            Variation { path: "initial.position.2".into(), dist: Distribution::Normal { mean: 0.0, sd: 1.0, low: Some(0.0), high: None } },
            Variation { path: "plant.Ix".into(), dist: Distribution::Relative { fraction: 0.1 } },
            Variation { path: "controller.position.p".into(), dist: Distribution::Choice { values: vec![7.0, 9.0, 11.0] } },
        ];
        let s = Sampler::new(&base, vary).unwrap();
        let n = 20_000;
        let draws: Vec<Vec<f64>> = (0..n).map(|i| s.values(11, i).unwrap()).collect();
        let mean = |j: usize| draws.iter().map(|d| d[j]).sum::<f64>() / n as f64;
        let sd = |j: usize| (draws.iter().map(|d| (d[j] - mean(j)).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!((mean(0) - 2.0).abs() < 0.02 && (sd(0) - 2.0 / 12f64.sqrt()).abs() < 0.01);
        assert!((mean(1) - 0.5).abs() < 0.003 && (sd(1) - 0.1).abs() < 0.003);
        // half-normal: mean sqrt(2/π)
        assert!(draws.iter().all(|d| d[2] >= 0.0));
        assert!((mean(2) - (2.0 / std::f64::consts::PI).sqrt()).abs() < 0.02);
        assert!(draws.iter().all(|d| (d[3] - 2.3e-3).abs() <= 0.1 * 2.3e-3 + 1e-18));
        assert!((mean(3) - 2.3e-3).abs() < 4e-6); // about 4 standard errors
        for v in [7.0, 9.0, 11.0] {
            let share = draws.iter().filter(|d| d[4] == v).count() as f64 / n as f64;
            assert!((share - 1.0 / 3.0).abs() < 0.015, "{v}: {share}");
        }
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
                Status::Failed => panic!("{}", o.message),
            }
        }
    }

    #[test]
    fn bad_specs_are_rejected() {
        let base = Scenario::default();
        let bad = |path: &str, dist| Sampler::new(&base, vec![Variation { path: path.into(), dist }]).unwrap_err().to_string();
        assert!(bad("vehicle.mass", Distribution::Relative { fraction: 0.1 }).starts_with("montecarlo.vary.vehicle.mass"));
        assert!(bad("vehicle.m", Distribution::Uniform { low: 1.0, high: 1.0 }).contains("low < high"));
        assert!(bad("vehicle.m", Distribution::Relative { fraction: 1.5 }).contains("fraction < 1"));
        assert!(bad("vehicle.m", Distribution::Choice { values: vec![] }).contains("at least one"));
        assert!(bad("vehicle.m", Distribution::Normal { mean: 0.0, sd: 0.0, low: None, high: None }).contains("sd > 0"));
    }
}
