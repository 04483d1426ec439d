//! A counter-based random number generator: the `k`-th number of run `i` under
//! `seed` is a pure function of `(seed, i, k)`, so a batch draws the same samples
//! whatever the thread count, the chunking or the machine.
//!
//! The mixer is SplitMix64's finaliser (Steele, Lea & Flood 2014), a bijection on
//! 64 bits with full avalanche, applied to the key words one after another.
//! Standard normals come from Box–Muller ([`normal_pair`]).

use crate::numerics::lanes::F;
use crate::numerics::math;

#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// 64 random bits for key `(seed, run, stream, k)`.
#[inline]
pub fn bits(seed: u64, run: u64, stream: u64, k: u64) -> u64 {
    Stream::new(seed, run, stream).bits(k)
}

/// 2^-53
const ULP53: f64 = 1.0 / (1u64 << 53) as f64;

/// A uniform number in `[0, 1)` with 53 random bits.
#[inline]
pub fn uniform(seed: u64, run: u64, stream: u64, k: u64) -> f64 {
    (bits(seed, run, stream, k) >> 11) as f64 * ULP53
}

/// The pair of independent standard normals number `j` of `(seed, run, stream)`:
/// Box–Muller on the two uniforms of counters `2j` and `2j + 1`,
/// `r = sqrt(−2 ln u₁)`, `(r cos 2πu₂, r sin 2πu₂)`, with `u₁ ∈ (0, 1]` (53 bits,
/// never 0, so `ln` is finite and `|z| <= 8.58`) and `u₂ ∈ [0, 1)`. Only
/// [`crate::numerics::math`] functions: the same bits on every machine.
#[inline]
pub fn normal_pair(seed: u64, run: u64, stream: u64, j: u64) -> (f64, f64) {
    Stream::new(seed, run, stream).normal_pair(j)
}

/// The standard normal number `k` of `(seed, run, stream)`: element `k mod 2` of
/// [`normal_pair`]`(…, k / 2)`, so normals `2j` and `2j + 1` come from one pair and
/// a stream used for normals must not also be used for [`uniform`] draws.
#[inline]
pub fn normal(seed: u64, run: u64, stream: u64, k: u64) -> f64 {
    let (a, b) = normal_pair(seed, run, stream, k >> 1);
    if k & 1 == 0 {
        a
    } else {
        b
    }
}

/// The key `(seed, run, stream)` mixed once: [`Stream::bits`]`(k)` equals
/// [`bits`]`(seed, run, stream, k)` at a quarter of the cost (one mix per number).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stream(u64);

impl Stream {
    /// The stream of key `(seed, run, stream)`.
    #[inline]
    pub fn new(seed: u64, run: u64, stream: u64) -> Self {
        let mut z = mix(seed.wrapping_add(GOLDEN));
        z = mix(z ^ run.wrapping_mul(GOLDEN).wrapping_add(0x632b_e59b_d9b4_e019));
        Stream(mix(z ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03).wrapping_add(0x8cb9_2ba7_2f3d_8dd7)))
    }

    /// The 64 bits of counter `k`: [`bits`]`(seed, run, stream, k)`.
    #[inline(always)]
    pub fn bits(&self, k: u64) -> u64 {
        mix(self.0 ^ k.wrapping_mul(0xaef1_7502_108e_f2d9).wrapping_add(GOLDEN))
    }

    /// The two uniforms of [`normal_pair`]: `(u₁ ∈ (0, 1], u₂ ∈ [0, 1))`.
    #[inline(always)]
    pub fn box_muller_uniforms(&self, j: u64) -> (f64, f64) {
        let k = j.wrapping_mul(2);
        let u1 = ((self.bits(k) >> 11) + 1) as f64 * ULP53;
        let u2 = (self.bits(k.wrapping_add(1)) >> 11) as f64 * ULP53;
        (u1, u2)
    }

    /// [`normal_pair`]`(seed, run, stream, j)`.
    #[inline(always)]
    pub fn normal_pair(&self, j: u64) -> (f64, f64) {
        let (u1, u2) = self.box_muller_uniforms(j);
        let r = math::sqrt(-2.0 * math::ln(u1));
        let (s, c) = math::sin_cos(std::f64::consts::TAU * u2);
        (r * c, r * s)
    }
}

/// [`Stream::normal_pair`] on `N` lanes (one stream per lane): the same bits per
/// lane as the scalar function, the logarithms and the sines in lane loops.
#[inline(always)]
pub fn normal_pair_lanes<const N: usize>(streams: &[Stream; N], j: u64) -> (F<N>, F<N>) {
    let mut r = [0.0; N];
    let mut angle = [0.0; N];
    for lane in 0..N {
        let (u1, u2) = streams[lane].box_muller_uniforms(j);
        r[lane] = u1;
        angle[lane] = std::f64::consts::TAU * u2;
    }
    for x in r.iter_mut() {
        *x = math::sqrt(-2.0 * math::ln(*x));
    }
    let (s, c) = math::sin_cos_f(F(angle));
    let r = F(r);
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_moments_and_independence() {
        let n = 200_000u64;
        let (mut s, mut s2, mut cross) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let u = uniform(1, i, 0, 0);
            let v = uniform(1, i, 1, 0);
            assert!((0.0..1.0).contains(&u));
            s += u;
            s2 += u * u;
            cross += (u - 0.5) * (v - 0.5);
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // standard errors: 0.29/√n ≈ 6.5e-4 for the mean
        assert!((mean - 0.5).abs() < 4e-3, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "{var}");
        assert!((cross / n as f64).abs() < 2e-3);
    }

    #[test]
    fn normal_moments() {
        // fixed seed; standard errors for n = 10^6: mean 1e-3, variance 1.4e-3,
        // skewness 2.4e-3, kurtosis 4.9e-3 (sqrt(24/n)); tolerances are 5 of them
        let n = 1_000_000u64;
        let (mut s1, mut s2, mut s3, mut s4) = (0.0, 0.0, 0.0, 0.0);
        let mut max = 0.0f64;
        for k in 0..n {
            let z = normal(42, 0, 7, k);
            s1 += z;
            s2 += z * z;
            s3 += z * z * z;
            s4 += z * z * z * z;
            max = max.max(z.abs());
        }
        let nf = n as f64;
        let (m, v) = (s1 / nf, s2 / nf);
        assert!(m.abs() < 5e-3, "mean {m}");
        assert!((v - 1.0).abs() < 7e-3, "variance {v}");
        assert!((s3 / nf).abs() < 1.2e-2, "third moment {}", s3 / nf);
        assert!((s4 / nf - 3.0).abs() < 0.1, "fourth moment {}", s4 / nf); // E z^4 = 3, sd sqrt(96/n)
        let kurtosis = (s4 / nf) / (v * v);
        assert!((kurtosis - 3.0).abs() < 0.025 * 3.0, "kurtosis {kurtosis}");
        assert!(max < 8.6 && max > 4.0, "{max}");
        // the two halves of a pair are uncorrelated
        let mut cross = 0.0;
        for j in 0..200_000u64 {
            let (a, b) = normal_pair(42, 0, 8, j);
            cross += a * b;
        }
        assert!((cross / 200_000.0).abs() < 5.0 / 200_000f64.sqrt());
    }

    #[test]
    fn normal_lanes_and_streams_match_scalar() {
        let seeds = [0u64, 1, 99, u64::MAX, 5];
        let streams = seeds.map(|s| Stream::new(s, 3, 11));
        for j in [0u64, 1, 2, 1000, u64::MAX / 2] {
            let (a, b) = normal_pair_lanes(&streams, j);
            for lane in 0..seeds.len() {
                let (x, y) = normal_pair(seeds[lane], 3, 11, j);
                assert_eq!((a.0[lane].to_bits(), b.0[lane].to_bits()), (x.to_bits(), y.to_bits()));
                assert_eq!(normal(seeds[lane], 3, 11, 2 * j).to_bits(), x.to_bits());
                assert_eq!(normal(seeds[lane], 3, 11, 2 * j + 1).to_bits(), y.to_bits());
                assert_eq!(streams[lane].bits(j), bits(seeds[lane], 3, 11, j));
            }
            let (one, _) = normal_pair_lanes(&[streams[2]], j);
            assert_eq!(one.0[0].to_bits(), a.0[2].to_bits());
        }
    }

    #[test]
    fn keys_select_different_streams() {
        assert_ne!(bits(0, 0, 0, 0), bits(1, 0, 0, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 1, 0, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 0, 1, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 0, 0, 1));
        assert_eq!(bits(7, 3, 2, 1), bits(7, 3, 2, 1));
    }
}
