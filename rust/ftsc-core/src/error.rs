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
    /// That state: `P, η, Ṗ, η̇` (docs/semantics.md §3).
    pub state: [f64; 12],
    /// Everything recorded before it.
    pub partial: Run,
}

#[derive(Debug, Clone)]
pub enum Error {
    /// A scenario field has a value outside what is allowed.
    Config { path: String, value: String, allowed: String },
    /// The scenario text could not be read (unknown key, wrong type, bad syntax).
    Parse { path: String, message: String },
    /// The run produced a non-finite state.
    Diverged(Box<Divergence>),
    /// The caller asked the run to stop (Ctrl-C); it had reached `t` (s).
    Cancelled { t: f64 },
}

impl Error {
    pub fn config(path: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Error::Config { path: path.into(), value: value.to_string(), allowed: allowed.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config { path, value, allowed } => write!(f, "{path} = {value}: {allowed}"),
            Error::Parse { path, message } if path.is_empty() || path == "." => write!(f, "{message}"),
            Error::Parse { path, message } => write!(f, "{path}: {message}"),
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

pub type Result<T> = std::result::Result<T, Error>;
