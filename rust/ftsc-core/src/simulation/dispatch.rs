//! The closed loop compiled for the CPU at hand: the same source instantiated
//! with the vector extensions enabled, chosen at run time. Only IEEE operations
//! are used (the explicit fused multiply-adds of `math` are single correctly
//! rounded operations, instructions here and a software routine on the
//! baseline), so every path gives the same bits at every vector width.
//!
//! Which copy runs is a speed decision only, made once per process by
//! [`simd_paths`]: by what the CPU has, by its model where the widest copy is
//! measured to be slower (BENCHMARKS.md, "Which compiled copy runs"), and by the
//! `FTSC_SIMD` environment variable, which overrides both for benchmarking.
//! The workspace compiles without hardware gathers (`.cargo/config.toml`);
//! [`hardware_gathers`] tells whether this build did, because the choice on
//! CPUs with slow gathers depends on it.
//!
//! The crate's own unit tests are built without the vector copies (`cfg(test)`):
//! they run the baseline path, a third of the code to compile, while the Python
//! tests run the shipped library's vector path of the CPU at hand — both paths
//! are exercised, and their results are the same bits (the locked hashes of
//! `tests/test_bit_identity.py` hold for both).

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::simulation::build::run_lanes;
use crate::simulation::run::Run;
use crate::simulation::RunOptions;
use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

/// A compiled copy of the closed loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// x86-64's SSE2 (or the target's baseline elsewhere).
    Baseline,
    /// AVX2 with FMA.
    Avx2,
    /// AVX-512 (F, DQ, VL) with AVX2 and FMA.
    Avx512,
}

impl Simd {
    /// The name `FTSC_SIMD` takes.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Baseline => "baseline",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }
}

/// The copies the CPU at hand can run, widest first.
pub fn simd_available() -> Vec<Simd> {
    // (the crate's unit tests have only the baseline copy)
    #[allow(unused_mut)]
    let mut out = vec![Simd::Baseline];
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        let avx2 = std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        if avx2 {
            out.insert(0, Simd::Avx2);
            if std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
            {
                out.insert(0, Simd::Avx512);
            }
        }
    }
    out
}

/// `(family, model)` of an x86 CPU by CPUID (None elsewhere, or not Intel).
fn intel_model() -> Option<(u32, u32)> {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: CPUID leaves 0 and 1 exist on every x86-64 CPU (`__cpuid` is a
        // safe function from Rust 1.89 on, unsafe before: allow both)
        #[allow(unused_unsafe)]
        let (vendor, sig) = unsafe { (std::arch::x86_64::__cpuid(0), std::arch::x86_64::__cpuid(1)) };
        let intel = vendor.ebx == u32::from_le_bytes(*b"Genu") && vendor.edx == u32::from_le_bytes(*b"ineI");
        let base_family = (sig.eax >> 8) & 0xf;
        let family = if base_family == 0xf { base_family + ((sig.eax >> 20) & 0xff) } else { base_family };
        let model = ((sig.eax >> 4) & 0xf) | if base_family >= 6 { ((sig.eax >> 16) & 0xf) << 4 } else { 0 };
        if intel {
            return Some((family, model));
        }
    }
    None
}

/// The copies run by single runs and by blocks, with the reason.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimdPaths {
    /// The copy single runs use ([`crate::simulate`]).
    pub single: Simd,
    /// The copy blocks of [`crate::BLOCK`] lanes use.
    pub block: Simd,
    /// Why these: "auto", "cpu model" or "FTSC_SIMD".
    pub reason: &'static str,
}

/// Whether the vector copies of this build may use hardware gathers: false when
/// it was compiled with LLVM's `prefer-no-gather` tuning, as the workspace's
/// `.cargo/config.toml` asks (build.rs detects it).
pub fn hardware_gathers() -> bool {
    cfg!(ftsc_gathers)
}

/// Chooses the copies from the available ones, the CPU model, the override and
/// whether the copies use hardware gathers.
fn choose(available: &[Simd], model: Option<(u32, u32)>, request: Option<&str>, gathers: bool) -> Result<SimdPaths> {
    let widest = available[0];
    match request.map(str::trim) {
        None | Some("") | Some("auto") => {}
        Some(name) => {
            let all = [Simd::Avx512, Simd::Avx2, Simd::Baseline];
            let Some(&want) = all.iter().find(|s| s.name() == name) else {
                return Err(Error::config("FTSC_SIMD", format!("'{name}'"), "one of auto, avx512, avx2, baseline"));
            };
            if !available.contains(&want) {
                let names: Vec<_> = available.iter().map(|s| s.name()).collect();
                return Err(Error::config(
                    "FTSC_SIMD",
                    format!("'{name}'"),
                    format!("this CPU runs only {} (or auto)", names.join(", ")),
                ));
            }
            return Ok(SimdPaths { single: want, block: want, reason: "FTSC_SIMD" });
        }
    }
    // Skylake-SP / Cascade Lake / Cooper Lake (Intel family 6 model 85): gathers
    // are slow, so an AVX-512 copy compiled with them is slower than the AVX2
    // copy there; compiled without them it is the fastest (BENCHMARKS.md, "Which
    // compiled copy runs")
    if widest == Simd::Avx512 && model == Some((6, 85)) && gathers {
        return Ok(SimdPaths { single: Simd::Avx2, block: Simd::Avx2, reason: "cpu model" });
    }
    // a single run has no lanes across runs, but its six channels are padded to
    // eight for the powers: one 512-bit vector instead of two of 256 bits, and
    // twice the vector registers (a run 2-3 % faster than in the AVX2 copy on
    // Skylake-SP, BENCHMARKS.md)
    Ok(SimdPaths { single: widest, block: widest, reason: "auto" })
}

/// The copies this process runs (decided once; `FTSC_SIMD` = `auto`, `avx512`,
/// `avx2` or `baseline` overrides the choice). An invalid `FTSC_SIMD` is a
/// [`Error::Config`] of every run.
pub fn simd_paths() -> Result<SimdPaths> {
    static PATHS: OnceLock<Result<SimdPaths>> = OnceLock::new();
    PATHS
        .get_or_init(|| {
            let request = std::env::var("FTSC_SIMD").ok();
            choose(&simd_available(), intel_model(), request.as_deref(), hardware_gathers())
        })
        .clone()
}

/// `run_lanes` for one run in the copy [`simd_paths`] chose.
pub(crate) fn dispatch_one(sc: &Scenario, opts: &RunOptions) -> Result<Run> {
    let path = simd_paths()?.single;
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        fn avx512(scs: &[&Scenario; 1], opts: &RunOptions) -> [Result<Run>; 1] {
            run_lanes(scs, opts)
        }
        #[target_feature(enable = "avx2,fma")]
        fn avx2(scs: &[&Scenario; 1], opts: &RunOptions) -> [Result<Run>; 1] {
            run_lanes(scs, opts)
        }
        // SAFETY: simd_paths chooses only copies whose features were detected
        let [out] = match path {
            Simd::Avx512 => unsafe { avx512(&[sc], opts) },
            Simd::Avx2 => unsafe { avx2(&[sc], opts) },
            Simd::Baseline => run_lanes(&[sc], opts),
        };
        out
    }
    #[cfg(not(all(target_arch = "x86_64", not(test))))]
    {
        let _ = path;
        let [out] = run_lanes(&[sc], opts);
        out
    }
}

/// [`dispatch_one`] for blocks of `N` lanes, metrics only.
pub(crate) fn dispatch_block<const N: usize>(scs: &[&Scenario; N], cancel: Option<&AtomicBool>) -> [Result<Run>; N] {
    match simd_paths() {
        Ok(p) => block_on(p.block, scs, cancel),
        Err(e) => std::array::from_fn(|_| Err(e.clone())),
    }
}

/// A block in the copy `path`, which must be one of [`simd_available`].
pub(crate) fn block_on<const N: usize>(
    path: Simd,
    scs: &[&Scenario; N],
    cancel: Option<&AtomicBool>,
) -> [Result<Run>; N] {
    // both callers pass a copy of simd_available() (simd_paths chooses among them,
    // simulate_block_on checks)
    debug_assert!(simd_available().contains(&path), "{path:?} is not available on this CPU");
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
        match path {
            // SAFETY: the path's features were detected on this CPU (see above)
            Simd::Avx512 => return unsafe { avx512(scs, &opts) },
            Simd::Avx2 => return unsafe { avx2(scs, &opts) },
            Simd::Baseline => {}
        }
    }
    run_lanes(scs, &opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    const X86: [Simd; 3] = [Simd::Avx512, Simd::Avx2, Simd::Baseline];

    #[test]
    fn auto_takes_the_widest_copy_for_both_but_on_skylake_sp_with_gathers() {
        for gathers in [false, true] {
            let p = choose(&X86, Some((6, 143)), None, gathers).unwrap();
            assert_eq!((p.single, p.block, p.reason), (Simd::Avx512, Simd::Avx512, "auto"));
            let p = choose(&X86[1..], None, None, gathers).unwrap();
            assert_eq!((p.single, p.block), (Simd::Avx2, Simd::Avx2));
            let p = choose(&X86[2..], None, None, gathers).unwrap();
            assert_eq!((p.single, p.block), (Simd::Baseline, Simd::Baseline));
        }
        let p = choose(&X86, Some((6, 85)), Some("auto"), true).unwrap();
        assert_eq!((p.single, p.block, p.reason), (Simd::Avx2, Simd::Avx2, "cpu model"));
        let p = choose(&X86, Some((6, 85)), Some("auto"), false).unwrap();
        assert_eq!((p.single, p.block, p.reason), (Simd::Avx512, Simd::Avx512, "auto"));
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_workspace_builds_without_gathers() {
        // .cargo/config.toml applies to `cargo test` as to the wheel's build
        assert!(!hardware_gathers(), "built without .cargo/config.toml's prefer-no-gather");
    }

    #[test]
    fn the_override_wins_and_is_checked() {
        let p = choose(&X86, Some((6, 85)), Some("avx512"), true).unwrap();
        assert_eq!((p.single, p.block, p.reason), (Simd::Avx512, Simd::Avx512, "FTSC_SIMD"));
        let p = choose(&X86, None, Some(" baseline "), false).unwrap();
        assert_eq!((p.single, p.block), (Simd::Baseline, Simd::Baseline));
        let e = choose(&X86, None, Some("avx3"), false).unwrap_err().to_string();
        assert!(e.contains("FTSC_SIMD = 'avx3'") && e.contains("auto, avx512, avx2, baseline"), "{e}");
        let e = choose(&X86[1..], None, Some("avx512"), false).unwrap_err().to_string();
        assert!(e.contains("this CPU runs only avx2, baseline"), "{e}");
    }
}
