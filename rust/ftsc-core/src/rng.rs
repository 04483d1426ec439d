//! A counter-based random number generator: the `k`-th number of run `i` under
//! `seed` is a pure function of `(seed, i, k)`, so a batch draws the same samples
//! whatever the thread count, the chunking or the machine.
//!
//! The mixer is SplitMix64's finaliser (Steele, Lea & Flood 2014), a bijection on
//! 64 bits with full avalanche, applied to the key words one after another.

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
    let mut z = mix(seed.wrapping_add(GOLDEN));
    z = mix(z ^ run.wrapping_mul(GOLDEN).wrapping_add(0x632b_e59b_d9b4_e019));
    z = mix(z ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03).wrapping_add(0x8cb9_2ba7_2f3d_8dd7));
    mix(z ^ k.wrapping_mul(0xaef1_7502_108e_f2d9).wrapping_add(GOLDEN))
}

/// A uniform number in `[0, 1)` with 53 random bits.
#[inline]
pub fn uniform(seed: u64, run: u64, stream: u64, k: u64) -> f64 {
    (bits(seed, run, stream, k) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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
    fn keys_select_different_streams() {
        assert_ne!(bits(0, 0, 0, 0), bits(1, 0, 0, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 1, 0, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 0, 1, 0));
        assert_ne!(bits(0, 0, 0, 0), bits(0, 0, 0, 1));
        assert_eq!(bits(7, 3, 2, 1), bits(7, 3, 2, 1));
    }
}
