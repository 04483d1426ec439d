//! Whether the RK4 step and the control period resolve the fastest known modes
//! of a scenario (docs/semantics.md §25): the attitude command filter, the
//! disturbance observers and the motor lag, linear modes whose rates the
//! scenario fixes. RK4 on a decaying mode of rate λ is unstable once `λ dt`
//! exceeds about 2.785 (the real-axis edge of its stability region): such a step
//! is rejected. Long before that the mode is integrated badly and the coupled
//! loop may go wrong (Case I at `ω dt = 2.5` swings out to 60 m), so past
//! `λ dt = 1` — or, in sampled control, past `λ T = 1` for the filter and the
//! observers held over the control period `T` — a run is flagged.

use crate::error::{short, Error, Result};
use crate::scenario::Scenario;

/// The real-axis edge of RK4's stability region, `λ dt` (≈ 2.7853).
pub const RK4_STABILITY: f64 = 2.785;
/// `λ dt` (or `λ T`) past which a run is flagged as numerically unsound.
pub const SOUND_LIMIT: f64 = 1.0;

/// One fast mode: the field that sets it, what it is, its rate (1/s), and
/// whether RK4 integrates it (else it is held over the control period).
#[derive(Clone, Debug, PartialEq)]
pub struct FastMode {
    /// The scenario field that sets the rate (`"controller.filter.omega"`, …).
    pub path: &'static str,
    /// What the mode is, as the error and warning messages name it.
    pub what: &'static str,
    /// Its decay rate `λ` (1/s).
    pub rate: f64,
    /// RK4 integrates it (judged by `λ dt`); else it is advanced only at the
    /// controller updates (sampled control, judged by `λ T`).
    pub integrated: bool,
}

impl Scenario {
    /// The scenario's fast modes (those switched on).
    pub fn fast_modes(&self) -> Vec<FastMode> {
        let sampled = self.control_every() > 0;
        let filter = self.controller.filter().fast_pole();
        let mut out = vec![FastMode {
            path: "controller.filter.omega",
            what: "the attitude command filter's faster pole",
            rate: filter,
            integrated: !sampled,
        }];
        for (path, o) in
            [("observer.position.kd", &self.observer.position), ("observer.attitude.kd", &self.observer.attitude)]
        {
            if o.enabled {
                out.push(FastMode {
                    path,
                    what: "a disturbance observer's rate k_d",
                    rate: o.kd,
                    integrated: !sampled,
                });
            }
        }
        if self.actuators.time_constant > 0.0 {
            out.push(FastMode {
                path: "actuators.time_constant",
                what: "the motor lag's rate 1/T_m",
                rate: 1.0 / self.actuators.time_constant,
                integrated: true,
            });
        }
        out
    }

    /// The step against the modes RK4 integrates: an error when RK4 is unstable
    /// on one of them.
    pub(crate) fn check_step_stability(&self) -> Result<()> {
        let dt = self.simulation.dt;
        for m in self.fast_modes().iter().filter(|m| m.integrated) {
            if m.rate * dt > RK4_STABILITY {
                return Err(Error::config(
                    "simulation.dt",
                    dt,
                    format!(
                        "RK4 is unstable on {} ({} sets {} 1/s: rate·dt = {} > {RK4_STABILITY}); use dt <= {:.3e}",
                        m.what,
                        m.path,
                        short(m.rate),
                        fixed3(m.rate * dt),
                        SOUND_LIMIT / m.rate
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Why a valid scenario's results are numerically doubtful, if they are: the
    /// first fast mode the step or the control period does not resolve.
    pub fn step_warning(&self) -> Option<String> {
        let dt = self.simulation.dt;
        let period = self.control_every() as f64 * dt;
        self.fast_modes().into_iter().find_map(|m| {
            let (h, name) = if m.integrated { (dt, "simulation.dt") } else { (period, "the control period") };
            (m.rate * h > SOUND_LIMIT).then(|| {
                format!(
                    "{name} = {h} s does not resolve {} ({} sets {} 1/s: rate·{} = {} > {SOUND_LIMIT}); \
                     the results are numerically unsound, use a step of at most {:.3e} s",
                    m.what,
                    m.path,
                    short(m.rate),
                    if m.integrated { "dt" } else { "T" },
                    fixed3(m.rate * h),
                    SOUND_LIMIT / m.rate
                )
            })
        })
    }
}

/// `rate·dt` to three decimals, or three significant digits when it is large.
fn fixed3(x: f64) -> String {
    if x.abs() < 1e6 {
        format!("{x:.3}")
    } else {
        format!("{x:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_step_is_sound_and_coarse_steps_are_flagged_then_rejected() {
        let mut sc = Scenario::paper("case2-do").unwrap();
        assert_eq!(sc.step_warning(), None);
        // ω = 50, ζ = 1: the filter's poles are both at 50 1/s
        sc.simulation.dt = 0.03;
        let w = sc.step_warning().unwrap();
        assert!(w.starts_with("simulation.dt = 0.03 s does not resolve the attitude command filter"), "{w}");
        assert!(w.contains("rate·dt = 1.500 > 1"), "{w}");
        sc.simulation.dt = 0.06;
        let e = sc.validate().unwrap_err().to_string();
        assert!(e.starts_with("simulation.dt = 0.06: RK4 is unstable on the attitude command filter"), "{e}");
        // an overdamped filter's faster pole is faster than its ω: ω (ζ + sqrt(ζ² − 1))
        let mut over = Scenario::default();
        if let crate::scenario::ControllerSpec::Ftsc { filter, .. } = &mut over.controller {
            filter.zeta = 1.25;
        }
        assert_eq!(over.fast_modes()[0].rate, 100.0);
        // a pole that overflows is refused by name, not judged an infinite rate
        if let crate::scenario::ControllerSpec::Ftsc { filter, .. } = &mut over.controller {
            (filter.omega, filter.zeta) = (1e10, 1e300);
        }
        let e = over.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("controller.filter = {omega = 10000000000, zeta = 1e300}: makes the filter's faster pole"),
            "{e}"
        );
        if let crate::scenario::ControllerSpec::Ftsc { filter, .. } = &mut over.controller {
            filter.omega = 50.0;
        }
        // ζ² overflows but the pole does not: 2ζω, judged as a rate, quoted short
        if let crate::scenario::ControllerSpec::Ftsc { filter, .. } = &mut over.controller {
            filter.zeta = 1e155;
        }
        assert_eq!(over.fast_modes()[0].rate, 50.0 * 2e155);
        let e = over.validate().unwrap_err().to_string();
        assert!(e.contains("controller.filter.omega sets 1e157 1/s: rate·dt = 1.000e154 > 2.785"), "{e}");
        let mut fast = Scenario::default();
        if let crate::scenario::ControllerSpec::Ftsc { filter, .. } = &mut fast.controller {
            filter.omega = 1e300;
        }
        let e = fast.validate().unwrap_err().to_string();
        assert!(e.len() < 300 && !e.contains("0000000000") && e.contains("sets 1e300 1/s: rate·dt = 1.000e297"), "{e}");
        // sampled control: the filter and observers are held, not integrated
        let mut s = Scenario::paper("case2-do").unwrap();
        s.simulation.control_rate = 40.0;
        let w = s.step_warning().unwrap();
        assert!(w.starts_with("the control period = 0.025 s does not resolve"), "{w}");
        s.validate().unwrap();
    }
}
