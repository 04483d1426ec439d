//! External disturbances `d(t)` (docs/semantics.md §3, §9): a sum of switched constant and
//! sinusoid terms per channel, in absolute time.

use std::cell::Cell;

use crate::numerics::lanes::{gather, F};
use crate::numerics::math;
use crate::scenario::{Channel, DisturbanceKind, DisturbanceTerm};

#[derive(Clone, Copy, Debug)]
struct Term<const N: usize> {
    channel: Channel,
    kind: DisturbanceKind,
    amplitude: F<N>,
    frequency: F<N>,
    phase: F<N>,
    t_on: F<N>,
}

#[derive(Clone, Debug)]
pub struct Disturbance<const N: usize> {
    terms: Vec<Term<N>>,
    /// The last `(t, d(t))`: RK4's stages 2 and 3 share their time, so each step
    /// evaluates the sinusoids at three times, not four.
    last: Cell<(f64, [F<N>; 6])>,
}

impl<const N: usize> Default for Disturbance<N> {
    fn default() -> Self {
        Self::from_terms(Vec::new())
    }
}

impl<const N: usize> Disturbance<N> {
    /// The term lists of all lanes must have the same channels and kinds in the
    /// same order (the batch engine groups runs so); values may differ.
    pub fn new(terms: &[&[DisturbanceTerm]; N]) -> Self {
        let count = terms[0].len();
        let terms = (0..count)
            .map(|j| {
                let t: [DisturbanceTerm; N] = std::array::from_fn(|k| terms[k][j]);
                Term {
                    channel: t[0].channel,
                    kind: t[0].kind,
                    amplitude: gather(&t, |t| t.amplitude),
                    frequency: gather(&t, |t| t.frequency),
                    phase: gather(&t, |t| t.phase),
                    t_on: gather(&t, |t| t.t_on),
                }
            })
            .collect();
        Self::from_terms(terms)
    }

    fn from_terms(terms: Vec<Term<N>>) -> Self {
        // NaN equals no time, so the first call computes
        Self { terms, last: Cell::new((f64::NAN, [F::splat(0.0); 6])) }
    }

    /// Whether two runs' term lists can share a block.
    pub fn same_structure(a: &[DisturbanceTerm], b: &[DisturbanceTerm]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.channel == y.channel && x.kind == y.kind)
    }

    /// `d(t)`: a term is 0 for `t < t_on` and on for `t ≥ t_on` (one time for all lanes).
    #[inline(always)]
    pub fn at(&self, t: f64) -> [F<N>; 6] {
        if self.terms.is_empty() {
            return [F::splat(0.0); 6];
        }
        let (t_last, d_last) = self.last.get();
        if t == t_last {
            return d_last;
        }
        let d = self.compute(F::splat(t));
        self.last.set((t, d));
        d
    }

    /// [`Self::at`] with each lane at its own time (lanes of an independent stepper).
    #[inline(always)]
    pub fn at_lanes(&self, t: F<N>) -> [F<N>; 6] {
        if self.terms.is_empty() {
            return [F::splat(0.0); 6];
        }
        self.compute(t)
    }

    #[inline(always)]
    fn compute(&self, t: F<N>) -> [F<N>; 6] {
        let mut d = [F::splat(0.0); 6];
        for term in &self.terms {
            let on = t.cmp(term.t_on, |t, on| t >= on);
            if !on.any() {
                continue; // (not yet on anywhere: skip the sine)
            }
            let value = match term.kind {
                DisturbanceKind::Constant => term.amplitude,
                DisturbanceKind::Sine => term.amplitude * math::sin_f(term.frequency * t + term.phase),
            };
            let ch = term.channel.index();
            // each channel by a constant index, so that `d` stays in registers:
            // stored at an index known at run time, a single run's channels were
            // read back as vectors spanning those stores, which the store buffer
            // cannot forward (BENCHMARKS.md, Zen 3: about 2 % of a single run)
            for (c, dc) in d.iter_mut().enumerate() {
                if c == ch {
                    *dc = on.select(*dc + value, *dc);
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn at(d: &Disturbance<1>, t: f64) -> [f64; 6] {
        d.at(t).map(|x| x.0[0])
    }

    #[test]
    fn case2_terms_switch_on_at_3s() {
        let sc = Scenario::paper("case2").unwrap();
        let d = Disturbance::new(&[&sc.disturbance[..]]);
        assert_eq!(at(&d, 2.999_999), [0.0; 6]);
        let t = 3.5;
        let got = at(&d, t);
        assert_eq!(got[0], 2.0);
        assert!((got[1] - 4.0 * (5.0 * t).sin()).abs() < 1e-15);
        assert!((got[2] - 3.0 * (4.0 * t).sin()).abs() < 1e-15);
        assert_eq!(&got[3..], &[0.0; 3]);
        assert_eq!(at(&d, 3.0)[0], 2.0);
    }

    #[test]
    fn terms_on_one_channel_add() {
        let term = DisturbanceTerm { channel: Channel::Theta, amplitude: 0.5, ..Default::default() };
        let terms = [term, DisturbanceTerm { t_on: 1.0, ..term }];
        let d = Disturbance::new(&[&terms[..]]);
        assert_eq!(at(&d, 0.5)[4], 0.5);
        assert_eq!(at(&d, 1.5)[4], 1.0);
    }
}
