//! What a run returns: the recorded signals (one row per recorded step, the
//! columns of [`SIGNALS`]), the metrics, and the steps the metrics were taken
//! against (docs/semantics.md §12).

use crate::simulation::metrics::Metrics;

/// One recorded signal: its name and, per channel, the column key, the symbol and
/// the unit (docs/semantics.md §12).
#[derive(Clone, Copy, Debug)]
pub struct Signal {
    pub name: &'static str,
    /// `(key, symbol, unit)` per channel; the column is `name.key` (`name` alone
    /// for a one-channel signal).
    pub channels: &'static [(&'static str, &'static str, &'static str)],
}

impl Signal {
    pub const fn width(&self) -> usize {
        self.channels.len()
    }
}

const XYZ_M: [(&str, &str, &str); 3] = [("x", "x", "m"), ("y", "y", "m"), ("z", "z", "m")];
const D6: [(&str, &str, &str); 6] = [
    ("x", "dx", "m/s²"),
    ("y", "dy", "m/s²"),
    ("z", "dz", "m/s²"),
    ("phi", "dφ", "rad/s²"),
    ("theta", "dθ", "rad/s²"),
    ("psi", "dψ", "rad/s²"),
];

/// Recorded signals, in column order (docs/semantics.md §12).
pub const SIGNALS: [Signal; 14] = [
    Signal { name: "t", channels: &[("", "t", "s")] },
    Signal { name: "position", channels: &XYZ_M },
    Signal { name: "attitude", channels: &[("phi", "φ", "rad"), ("theta", "θ", "rad"), ("psi", "ψ", "rad")] },
    Signal { name: "velocity", channels: &[("x", "ẋ", "m/s"), ("y", "ẏ", "m/s"), ("z", "ż", "m/s")] },
    Signal {
        name: "attitude_rate",
        channels: &[("phi", "φ̇", "rad/s"), ("theta", "θ̇", "rad/s"), ("psi", "ψ̇", "rad/s")],
    },
    Signal { name: "position_ref", channels: &[("x", "x_d", "m"), ("y", "y_d", "m"), ("z", "z_d", "m")] },
    Signal {
        name: "attitude_ref", channels: &[("phi", "φ_d", "rad"), ("theta", "θ_d", "rad"), ("psi", "ψ_d", "rad")]
    },
    Signal { name: "virtual_control", channels: &[("x", "Ux", "m/s²"), ("y", "Uy", "m/s²"), ("z", "Uz", "m/s²")] },
    Signal { name: "thrust", channels: &[("", "U_F", "N")] },
    Signal { name: "torque", channels: &[("x", "τx", "N·m"), ("y", "τy", "N·m"), ("z", "τz", "N·m")] },
    Signal {
        name: "rotor_speed",
        channels: &[("1", "ω1", "rad/s"), ("2", "ω2", "rad/s"), ("3", "ω3", "rad/s"), ("4", "ω4", "rad/s")],
    },
    Signal { name: "disturbance", channels: &D6 },
    Signal {
        name: "disturbance_estimate",
        channels: &[
            ("x", "D̂x", "m/s²"),
            ("y", "D̂y", "m/s²"),
            ("z", "D̂z", "m/s²"),
            ("phi", "D̂φ", "rad/s²"),
            ("theta", "D̂θ", "rad/s²"),
            ("psi", "D̂ψ", "rad/s²"),
        ],
    },
    Signal {
        name: "sliding",
        channels: &[
            ("x", "s_x", "m/s"),
            ("y", "s_y", "m/s"),
            ("z", "s_z", "m/s"),
            ("phi", "s_φ", "rad/s"),
            ("theta", "s_θ", "rad/s"),
            ("psi", "s_ψ", "rad/s"),
        ],
    },
];

/// Number of recorded columns.
pub const N_COLUMNS: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < SIGNALS.len() {
        n += SIGNALS[k].width();
        k += 1;
    }
    n
};

/// The result of a run: recorded rows and metrics.
#[derive(Clone, Debug)]
pub struct Run {
    /// Row-major `rows × N_COLUMNS` (empty when recording is off).
    pub data: Vec<f64>,
    pub rows: usize,
    pub metrics: Metrics,
    /// RK4 steps completed.
    pub steps: u64,
    /// The step `set-point − initial` each channel x, y, z, φ, θ, ψ was asked to
    /// make (NaN where there is none: φ, θ, references that are not set-points).
    pub step: [f64; 6],
    /// The final set-point of each channel (NaN where there is none).
    pub set_point: [f64; 6],
    /// Why the results are numerically doubtful, if they are
    /// ([`crate::Scenario::step_warning`]).
    pub warning: Option<String>,
}
