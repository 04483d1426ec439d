//! Scenarios drawn from a base scenario and a list of variations (field path →
//! distribution): the sampled values of run `run` and its validated scenario,
//! with its own `simulation.seed` for the stochastic inputs ([`run_seed`]).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::batch::distribution::{check_dist, draw, Distribution};
use crate::error::{Error, Result};
use crate::numerics::rng;
use crate::scenario::{PlantSpec, Scenario};

/// A field path (`"plant.m"`, `"disturbance.0.amplitude"`, `"initial.position.2"`)
/// and its distribution.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    /// Dotted path of a numeric scenario field; list items by index. A `[plant]`
    /// override absent from the base is allowed (its nominal is `[vehicle]`'s).
    pub path: String,
    /// How the field is drawn.
    pub dist: Distribution,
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

impl Sampler {
    /// Checks the base scenario, every distribution and that every path names a
    /// numeric field of the base (or an absent plant override).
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
            let integer = found
                .as_ref()
                .is_some_and(|f| f.is_u64() && (v.path.ends_with("record_every") || v.path == "simulation.seed"));
            prepared.push(Prepared { path, dist: v.dist, nominal, integer });
        }
        Ok(Self { base: value, vary: prepared })
    }

    /// Number of variations (the length of each run's values).
    pub fn len(&self) -> usize {
        self.vary.len()
    }

    /// No variation: every run is the base scenario (with its own seed).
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
        if values.len() != self.len() {
            // zip would leave the rest at their nominal values, or drop extra ones
            return Err(Error::config(
                "values",
                format!("[{} values]", values.len()),
                format!("must be one per variation ({})", self.len()),
            ));
        }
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
                serde_json::Number::from_f64(x)
                    .map(Value::Number)
                    .ok_or_else(|| Error::config(&path, x, "must be a finite number"))?
            };
        }
        let sc: Scenario =
            serde_json::from_value(doc).map_err(|e| Error::Parse { path: String::new(), message: e.to_string() })?;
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

#[cfg(test)]
mod tests {
    use super::*;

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
            Variation {
                path: "reference.yaw".into(),
                dist: Distribution::Normal { mean: 0.5, sd: 0.1, low: None, high: None },
            },
            Variation {
                path: "initial.position.2".into(),
                dist: Distribution::Normal { mean: 0.0, sd: 1.0, low: Some(0.0), high: None },
            },
            Variation { path: "plant.Ix".into(), dist: Distribution::Relative { fraction: 0.1 } },
            Variation {
                path: "controller.position.p".into(),
                dist: Distribution::Choice { values: vec![7.0, 9.0, 11.0] },
            },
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
    fn bad_specs_are_rejected() {
        let base = Scenario::default();
        let bad = |path: &str, dist| {
            Sampler::new(&base, vec![Variation { path: path.into(), dist }]).unwrap_err().to_string()
        };
        assert!(
            bad("vehicle.mass", Distribution::Relative { fraction: 0.1 }).starts_with("montecarlo.vary.vehicle.mass")
        );
        assert!(bad("vehicle.m", Distribution::Uniform { low: 1.0, high: 1.0 }).contains("low < high"));
        assert!(bad("vehicle.m", Distribution::Relative { fraction: 1.5 }).contains("fraction < 1"));
        assert!(bad("vehicle.m", Distribution::Choice { values: vec![] }).contains("at least one"));
        assert!(bad("vehicle.m", Distribution::Normal { mean: 0.0, sd: 0.0, low: None, high: None }).contains("sd > 0"));
    }
}
