//! The distributions a batch draws scenario fields from, their parameter rules
//! (checked here and only here) and the draws themselves: run `run`'s value of
//! field `stream` is a pure function of `(seed, run, stream)` through the
//! counter-based generator of [`crate::numerics::rng`] (docs/semantics.md §22).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::numerics::{math, rng};

/// How one scenario field is drawn.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(tag = "dist", rename_all = "lowercase", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[low, high)`.
    Uniform {
        /// Lower bound (finite, `< high`).
        low: f64,
        /// Upper bound (finite), excluded.
        high: f64,
    },
    /// Normal, optionally truncated to `[low, high]` (by rejection).
    Normal {
        /// Mean (finite).
        mean: f64,
        /// Standard deviation (finite, `> 0`).
        sd: f64,
        /// Lower truncation bound, included; `None`: unbounded below.
        #[serde(default)]
        low: Option<f64>,
        /// Upper truncation bound, included; `None`: unbounded above.
        #[serde(default)]
        high: Option<f64>,
    },
    /// Uniform on `nominal · [1 − fraction, 1 + fraction)`.
    Relative {
        /// Half-width relative to the field's nominal value, `0 ≤ fraction < 1`.
        fraction: f64,
    },
    /// One of `values`, each equally likely.
    Choice {
        /// The candidates (at least one, all finite).
        values: Vec<f64>,
    },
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

pub(crate) fn check_dist(path: &str, d: &Distribution) -> Result<()> {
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

/// Truncated normals are drawn by rejection; past this many tries the bounds are
/// too far in the tail and the run is marked invalid.
const MAX_REJECTIONS: u64 = 10_000;

pub(crate) fn draw(d: &Distribution, nominal: f64, seed: u64, run: u64, stream: u64, path: &[String]) -> Result<f64> {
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
