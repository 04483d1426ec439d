//! External disturbances `d(t)` (SPEC §3, §9): a sum of switched constant and
//! sinusoid terms per channel, in absolute time.

use crate::math;
use crate::scenario::{DisturbanceKind, DisturbanceTerm};

#[derive(Clone, Debug, Default)]
pub struct Disturbance {
    terms: Vec<DisturbanceTerm>,
}

impl Disturbance {
    pub fn new(terms: &[DisturbanceTerm]) -> Self {
        Self { terms: terms.to_vec() }
    }

    /// `d(t)`: a term is 0 for `t < t_on` and on for `t ≥ t_on`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> [f64; 6] {
        let mut d = [0.0; 6];
        for term in &self.terms {
            if t >= term.t_on {
                d[term.channel.index()] += match term.kind {
                    DisturbanceKind::Constant => term.amplitude,
                    DisturbanceKind::Sine => term.amplitude * math::sin(term.frequency * t + term.phase),
                };
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Channel, Scenario};

    #[test]
    fn case2_terms_switch_on_at_3s() {
        let sc = Scenario::paper("case2").unwrap();
        let d = Disturbance::new(&sc.disturbance);
        assert_eq!(d.at(2.999_999), [0.0; 6]);
        let t = 3.5;
        let got = d.at(t);
        assert_eq!(got[0], 2.0);
        assert!((got[1] - 4.0 * (5.0 * t).sin()).abs() < 1e-15);
        assert!((got[2] - 3.0 * (4.0 * t).sin()).abs() < 1e-15);
        assert_eq!(&got[3..], &[0.0; 3]);
        assert_eq!(d.at(3.0)[0], 2.0);
    }

    #[test]
    fn terms_on_one_channel_add() {
        let term = DisturbanceTerm { channel: Channel::Theta, amplitude: 0.5, ..Default::default() };
        let d = Disturbance::new(&[term, DisturbanceTerm { t_on: 1.0, ..term }]);
        assert_eq!(d.at(0.5)[4], 0.5);
        assert_eq!(d.at(1.5)[4], 1.0);
    }
}
