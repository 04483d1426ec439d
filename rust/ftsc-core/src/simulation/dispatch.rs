//! The closed loop compiled for the CPU at hand: the same source instantiated
//! with the vector extensions enabled, chosen at run time. Only IEEE operations
//! are used (the explicit fused multiply-adds of `math` are single correctly
//! rounded operations, instructions here and a software routine on the
//! baseline), so every path gives the same bits at every vector width.
//!
//! The crate's own unit tests are built without the vector copies (`cfg(test)`):
//! they run the baseline path, a third of the code to compile, while the Python
//! tests run the shipped library's vector path of the CPU at hand — both paths
//! are exercised, and their results are the same bits (the locked hashes of
//! `tests/test_bit_identity.py` hold for both).

use crate::error::Result;
use crate::scenario::Scenario;
use crate::simulation::build::run_lanes;
use crate::simulation::run::Run;
use crate::simulation::RunOptions;
use std::sync::atomic::AtomicBool;

/// `run_lanes` compiled for the CPU at hand: the same source instantiated with the
/// vector extensions enabled (AVX-512 for blocks, AVX2 for both; a single run is
/// fastest with AVX2) or for the baseline. Only IEEE operations are used (the
/// explicit fused multiply-adds of `math` are single correctly rounded operations,
/// instructions here and a software routine on the baseline), so every path gives
/// the same bits at every vector width.
pub(crate) fn dispatch_one(sc: &Scenario, opts: &RunOptions) -> Result<Run> {
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2(scs: &[&Scenario; 1], opts: &RunOptions) -> [Result<Run>; 1] {
            run_lanes(scs, opts)
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the feature was just detected on this CPU
            let [out] = unsafe { avx2(&[sc], opts) };
            return out;
        }
    }
    let [out] = run_lanes(&[sc], opts);
    out
}

/// [`dispatch_one`] for blocks of `N` lanes, metrics only: AVX-512 where the
/// CPU has it.
pub(crate) fn dispatch_block<const N: usize>(scs: &[&Scenario; N], cancel: Option<&AtomicBool>) -> [Result<Run>; N] {
    let opts = RunOptions { record: false, thin: 1, cancel };
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        fn avx512<const N: usize>(scs: &[&Scenario; N], opts: &RunOptions) -> [Result<Run>; N] {
            run_lanes(scs, opts)
        }
        #[target_feature(enable = "avx2,fma")]
        fn avx2<const N: usize>(scs: &[&Scenario; N], opts: &RunOptions) -> [Result<Run>; N] {
            run_lanes(scs, opts)
        }
        if std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the features were just detected on this CPU
            return unsafe { avx512(scs, &opts) };
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: as above
            return unsafe { avx2(scs, &opts) };
        }
    }
    run_lanes(scs, &opts)
}
