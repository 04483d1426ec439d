//! Sensors: what the controller and the observers see of the plant's output
//! `y = [X, Ẋ]`: `y_m = y + b + n`, a constant bias `b` and white Gaussian noise
//! `n` per component, seeded.
//!
//! The noise is a fresh draw at every controller update: once per RK4 step in
//! continuous mode (the same value at the four stages of the step, so that RK4
//! integrates a piecewise-constant input), once per period in sampled mode. Draw
//! `j` of components `2p, 2p + 1` is the normal pair `rng::normal_pair(seed, 0,
//! SENSOR_STREAM, 6 j + p)`.

use crate::numerics::lanes::{gather, F};
use crate::numerics::rng::{normal_pair_lanes, Stream};
use crate::scenario::SensorSpec;

/// The random stream of the sensors.
pub const SENSOR_STREAM: u64 = crate::inputs::wind::STREAM_SENSORS;

#[derive(Clone, Copy, Debug)]
pub struct Sensors<const N: usize> {
    bias: [F<N>; 12],
    sd: [F<N>; 12],
    /// Components with noise on some lane (the batch engine groups runs by this).
    noisy: [bool; 12],
    streams: [Stream; N],
    ideal: bool,
    /// Bias or noise on φ, θ or ψ on some lane.
    attitude: bool,
}

impl<const N: usize> Sensors<N> {
    pub fn new(specs: &[SensorSpec; N], seeds: &[u64; N]) -> Self {
        let bias = specs.map(|s| s.bias.flat());
        let sd = specs.map(|s| s.noise.flat());
        let noisy = std::array::from_fn(|c| sd.iter().any(|v| v[c] != 0.0));
        Self {
            bias: std::array::from_fn(|c| gather(&bias, |b| b[c])),
            sd: std::array::from_fn(|c| gather(&sd, |s| s[c])),
            noisy,
            streams: seeds.map(|s| Stream::new(s, 0, SENSOR_STREAM)),
            ideal: specs.iter().all(SensorSpec::is_ideal),
            attitude: (3..6).any(|c| noisy[c] || bias.iter().any(|b| b[c] != 0.0)),
        }
    }

    /// What must be equal for two runs to share a block.
    pub fn structure(spec: &SensorSpec) -> (bool, [bool; 12]) {
        (spec.is_ideal(), spec.noise.flat().map(|v| v != 0.0))
    }

    pub fn is_ideal(&self) -> bool {
        self.ideal
    }

    /// Whether the measured attitude differs from the true one (then the
    /// controller's trigonometry is of the measured angles).
    pub fn perturbs_attitude(&self) -> bool {
        self.attitude
    }

    /// `b + n` for update `j`.
    #[inline]
    pub fn errors(&self, j: u64) -> [F<N>; 12] {
        let mut e = self.bias;
        for p in 0..6 {
            let (a, b) = (2 * p, 2 * p + 1);
            if self.noisy[a] || self.noisy[b] {
                let (na, nb) = normal_pair_lanes(&self.streams, 6 * j + p as u64);
                e[a] += self.sd[a] * na;
                e[b] += self.sd[b] * nb;
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::SensorChannels;

    #[test]
    fn bias_and_noise_statistics() {
        let spec = SensorSpec {
            noise: SensorChannels { velocity: [0.0, 0.2, 0.0], ..Default::default() },
            bias: SensorChannels { position: [0.1, 0.0, -0.3], ..Default::default() },
        };
        let s = Sensors::new(&[spec], &[42]);
        let n = 100_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for j in 0..n {
            let e = s.errors(j).map(|v| v.0[0]);
            assert_eq!((e[0], e[2], e[6], e[8]), (0.1, -0.3, 0.0, 0.0));
            sum += e[7];
            sq += e[7] * e[7];
        }
        let mean = sum / n as f64;
        let sd = (sq / n as f64 - mean * mean).sqrt();
        // standard errors 0.2/√n = 6e-4 (mean) and 0.2/√(2n) = 4.5e-4 (sd)
        assert!(mean.abs() < 3e-3, "{mean}");
        assert!((sd - 0.2).abs() < 2.5e-3, "{sd}");
    }

    #[test]
    fn seeded_and_lane_independent() {
        let spec =
            SensorSpec { noise: SensorChannels { attitude: [0.01; 3], ..Default::default() }, ..Default::default() };
        let two = Sensors::new(&[spec, spec], &[1, 2]);
        let (a, b) = (Sensors::new(&[spec], &[1]), Sensors::new(&[spec], &[2]));
        for j in 0..10 {
            let (e2, ea, eb) = (two.errors(j), a.errors(j), b.errors(j));
            for c in 0..12 {
                assert_eq!(e2[c].0[0].to_bits(), ea[c].0[0].to_bits());
                assert_eq!(e2[c].0[1].to_bits(), eb[c].0[0].to_bits());
            }
            assert_ne!(ea[3].0[0], eb[3].0[0]);
        }
    }
}
