//! What a run returns: the recorded signals (one row per recorded step, the
//! columns of [`SIGNALS`]), the metrics, and the steps the metrics were taken
//! against (docs/semantics.md §12).

use crate::simulation::metrics::Metrics;

/// One recorded signal: its name and, per channel, the column key, the symbol and
/// the unit (docs/semantics.md §12).
#[derive(Clone, Copy, Debug)]
pub struct Signal {
    /// The signal's name (`"position"`, …), the prefix of its columns.
    pub name: &'static str,
    /// `(key, symbol, unit)` per channel; the column is `name.key` (`name` alone
    /// for a one-channel signal).
    pub channels: &'static [(&'static str, &'static str, &'static str)],
}

impl Signal {
    /// Number of channels, i.e. of columns.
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

/// Each column's parts, in row order: the signal's name and the channel's key,
/// `None` for a one-channel signal. The one rule for column names: `name.key`,
/// or `name` alone ([`Run::column_names`], [`Run::column_index`]).
fn column_parts() -> impl Iterator<Item = (&'static str, Option<&'static str>)> {
    SIGNALS.iter().flat_map(|s| s.channels.iter().map(move |c| (s.name, (s.width() != 1).then_some(c.0))))
}

/// The result of a run: recorded rows and metrics.
///
/// A row holds the [`N_COLUMNS`] values of [`SIGNALS`] at one recorded time; a
/// column is named as the Python front and [`crate::schema::schema_json`] name it
/// ([`Run::column_names`]):
///
/// ```
/// use ftsc_core::{simulate, Run, Scenario};
/// let mut sc = Scenario::paper("case1").unwrap();
/// sc.simulation.duration = 0.5;
/// sc.simulation.record_every = 10;
/// let run = simulate(&sc).unwrap();
/// let t: Vec<f64> = run.column("t").unwrap().collect();
/// assert_eq!((t.len(), run.rows), (51, 51));
/// let z_end = run.column("position.z").unwrap().last().unwrap();
/// assert!(z_end > 0.0); // climbing to z_d = 2 m
/// assert_eq!(run.row(50).unwrap()[Run::column_index("position.z").unwrap()], z_end);
/// assert!(run.column("position.w").is_none() && run.row(51).is_none());
/// ```
#[derive(Clone, Debug)]
pub struct Run {
    /// Row-major `rows × N_COLUMNS` (empty when recording is off).
    pub data: Vec<f64>,
    /// Number of recorded rows (0 when recording is off).
    pub rows: usize,
    /// The run's metrics, over every recorded sample (also when recording or
    /// thinning drops rows).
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

impl Run {
    /// Every column name, in row order: `name.key`, or `name` alone for a
    /// one-channel signal (`"t"`, `"position.x"`, …, `"thrust"`, `"rotor_speed.1"`,
    /// …); [`N_COLUMNS`] of them.
    pub fn column_names() -> impl Iterator<Item = String> {
        column_parts().map(|(name, key)| match key {
            Some(key) => format!("{name}.{key}"),
            None => name.to_string(),
        })
    }

    /// Index within a row of the column `name` (as [`Run::column_names`] spells
    /// it); `None` for an unknown name.
    pub fn column_index(name: &str) -> Option<usize> {
        column_parts().position(|(signal, key)| match key {
            Some(key) => name.strip_prefix(signal).and_then(|rest| rest.strip_prefix('.')) == Some(key),
            None => name == signal,
        })
    }

    /// The values of column `name`, one per recorded row, in order (none when
    /// nothing was recorded); `None` for an unknown name.
    pub fn column(&self, name: &str) -> Option<impl Iterator<Item = f64> + '_> {
        let j = Self::column_index(name)?;
        Some(self.data.iter().skip(j).step_by(N_COLUMNS).copied())
    }

    /// Row `i` ([`N_COLUMNS`] values); `None` past the last recorded row.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let start = i.checked_mul(N_COLUMNS)?;
        self.data.get(start..start.checked_add(N_COLUMNS)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::simulation::simulate;

    /// Case I, 0.3 s, every 7th step recorded (the last step, 300, is not a row).
    fn recorded() -> (Scenario, Run) {
        let mut sc = Scenario::paper("case1").unwrap();
        sc.simulation.duration = 0.3;
        sc.simulation.record_every = 7;
        let run = simulate(&sc).unwrap();
        (sc, run)
    }

    #[test]
    fn columns_are_the_strided_data_on_the_recording_grid() {
        let (sc, run) = recorded();
        assert_eq!(run.rows, 300 / 7 + 1);
        assert_eq!(run.data.len(), run.rows * N_COLUMNS);
        // t = k dt with k = 7 r, multiplied as the loop does (docs/semantics.md §23)
        let t: Vec<f64> = run.column("t").unwrap().collect();
        let want: Vec<f64> = (0..run.rows as u64).map(|r| (7 * r) as f64 * sc.simulation.dt).collect();
        assert_eq!(t, want);
        assert_eq!(t.last(), Some(&(294.0 * 1e-3)));
        // the columns named are the documented offsets (docs/semantics.md §12)
        for (name, offset) in
            [("position.x", 1), ("attitude.psi", 6), ("thrust", 22), ("rotor_speed.1", 26), ("sliding.psi", 47)]
        {
            let col: Vec<f64> = run.column(name).unwrap().collect();
            let want: Vec<f64> = (0..run.rows).map(|r| run.data[r * N_COLUMNS + offset]).collect();
            assert_eq!(col, want, "{name}");
            assert_eq!(Run::column_index(name), Some(offset), "{name}");
        }
        // the set-point z_d = 2 m and the climb towards it
        assert!(run.column("position_ref.z").unwrap().all(|z| z == 2.0));
        let z: Vec<f64> = run.column("position.z").unwrap().collect();
        assert!(z[0] == 0.0 && z[run.rows - 1] > 0.0);
        // rows are the same slices
        for r in [0, 1, run.rows - 1] {
            assert_eq!(run.row(r).unwrap(), &run.data[r * N_COLUMNS..(r + 1) * N_COLUMNS]);
        }
        assert_eq!(run.row(run.rows), None);
        assert_eq!(run.row(usize::MAX), None);
    }

    #[test]
    fn names_are_the_schemas_and_unknown_names_have_no_column() {
        let v: serde_json::Value = serde_json::from_str(&crate::schema::schema_json()).unwrap();
        let columns: Vec<&str> = v["columns"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
        assert_eq!(columns.len(), N_COLUMNS);
        for (k, name) in columns.iter().enumerate() {
            assert_eq!(Run::column_index(name), Some(k), "{name}");
        }
        assert_eq!(Run::column_names().collect::<Vec<_>>(), columns);
        // independently of the schema: the §12 order, one-channel signals bare
        assert_eq!(&columns[..5], ["t", "position.x", "position.y", "position.z", "attitude.phi"]);
        assert_eq!(
            &columns[21..27],
            ["virtual_control.z", "thrust", "torque.x", "torque.y", "torque.z", "rotor_speed.1"]
        );
        assert_eq!(columns[N_COLUMNS - 1], "sliding.psi");
        for bad in ["", "t.", ".x", "position", "position.", "position.w", "positionx", "thrust.", "thrust.x", "T", "x"]
        {
            assert_eq!(Run::column_index(bad), None, "{bad:?}");
        }
        let (_, run) = recorded();
        assert!(run.column("position.w").is_none());
        // nothing recorded: every column is empty, no row
        let mut sc = Scenario::paper("case1").unwrap();
        sc.simulation.duration = 0.01;
        let empty = crate::simulation::simulate_with(&sc, false).unwrap();
        assert_eq!(empty.rows, 0);
        assert_eq!(empty.column("t").unwrap().count(), 0);
        assert_eq!(empty.column("sliding.psi").unwrap().count(), 0);
        assert_eq!(empty.row(0), None);
    }
}
