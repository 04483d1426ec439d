//! The core's errors: a plain enum, mapped one-to-one to Python exceptions by the
//! binding crate.

use std::fmt;

use crate::simulation::run::Run;

/// Where a run went non-finite, with the partial result up to that point.
#[derive(Debug, Clone)]
pub struct Divergence {
    /// Time (s) of the first state that is not finite or exceeds
    /// [`crate::simulation::closed_loop::DIVERGENCE_LIMIT`].
    pub t: f64,
    /// That state's 12 plant states (docs/semantics.md §15, §21): `P, η, Ṗ, η̇`
    /// for the paper plant, `P, η, v, ω` with body rates `ω` for the rigid body.
    pub state: [f64; 12],
    /// Everything recorded before it.
    pub partial: Run,
}

/// Every error of the core. Display writes the message the Python front shows.
///
/// Non-exhaustive: variants may be added, so a `match` outside this crate needs a
/// wildcard arm.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Error {
    /// A scenario field has a value outside what is allowed.
    Config {
        /// The field (`simulation.dt`, `montecarlo.vary.plant.m`, …) or the
        /// argument (`threads`, `runs`, `FTSC_SIMD`, …).
        path: String,
        /// The offending value as text ([`Error::config`] writes a long number in
        /// exponent form).
        value: String,
        /// The rule it breaks.
        allowed: String,
    },
    /// The scenario text could not be read (unknown key, wrong type, bad syntax).
    Parse {
        /// Where in the document, as a field path; empty or `.` for the whole
        /// document.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// The run's state went non-finite or past the divergence limit
    /// (docs/semantics.md §21); carries where, and the partial run.
    Diverged(Box<Divergence>),
    /// The caller asked the run to stop (Ctrl-C); it had reached `t` (s), NaN for
    /// a batch (its runs stop at their own times).
    Cancelled {
        /// Time (s) the run had reached; NaN for a batch.
        t: f64,
    },
}

/// A number as Display writes it, or in exponent form where that is long (Display
/// writes 1e300 in 301 digits; every integer ftsc reads, a u64, is at most 20).
pub(crate) fn short(x: f64) -> String {
    let text = x.to_string();
    if text.len() > 24 {
        format!("{x:e}")
    } else {
        text
    }
}

impl Error {
    /// An [`Error::Config`]. `value` is written with Display, except that a
    /// number whose Display is longer than 24 characters (1e300 has 301 digits)
    /// is written in exponent form.
    pub fn config(path: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        let mut value = value.to_string();
        // a float's Display writes 1e300 in 301 digits; every integer ftsc reads
        // (u64) is at most 20
        if value.len() > 24 {
            if let Ok(x) = value.parse::<f64>() {
                value = format!("{x:e}");
            }
        }
        Error::Config { path: path.into(), value, allowed: allowed.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config { path, value, allowed } => write!(f, "{path} = {value}: {allowed}"),
            Error::Parse { path, message } if path.is_empty() || path == "." => write!(f, "{message}"),
            Error::Parse { path, message } => write!(f, "{path}: {message}"),
            Error::Cancelled { t } if t.is_nan() => write!(f, "stopped on request"),
            Error::Cancelled { t } => write!(f, "stopped on request at t = {t} s"),
            Error::Diverged(d) => write!(
                f,
                "the run diverged at t = {} s: the state is no longer finite or exceeds 1e12 \
                 (position {:?}, attitude {:?}, velocity {:?}, attitude rate {:?}); \
                 reduce dt or check the gains and the disturbance",
                d.t,
                &d.state[0..3],
                &d.state[3..6],
                &d.state[6..9],
                &d.state[9..12]
            ),
        }
    }
}

impl std::error::Error for Error {}

/// `Result` with the core's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_quoted_short() {
        let huge = Error::config("simulation.dt", 1e300, "must not exceed simulation.duration = 10").to_string();
        assert_eq!(huge, "simulation.dt = 1e300: must not exceed simulation.duration = 10");
        assert_eq!(Error::config("x", 1e-300, "r").to_string(), "x = 1e-300: r");
        // what Display writes short stays as it is: floats, every u64, text
        assert_eq!(Error::config("x", 0.1 + 0.2, "r").to_string(), "x = 0.30000000000000004: r");
        assert_eq!(Error::config("x", u64::MAX, "r").to_string(), "x = 18446744073709551615: r");
        assert_eq!(Error::config("x", 2.5e-7, "r").to_string(), "x = 0.00000025: r");
        let text = "a".repeat(40);
        assert_eq!(Error::config("x", &text, "r").to_string(), format!("x = {text}: r"));
    }
}
