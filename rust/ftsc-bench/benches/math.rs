//! `math_lanes` over 8 lanes against 8 scalar calls (its own and `libm`'s).
//!
//! Each iteration evaluates `GROUPS` groups of 8 different inputs (so that the
//! branches inside `libm` cannot learn one input); divide the reported time by
//! `GROUPS` for ns per 8 evaluations. Inputs are in the ranges a quadrotor sees
//! (angles within ±π, asin arguments within ±1, atan2 of any quadrant). The
//! `avx2`/`avx512` rows are the lane versions compiled inside
//! `#[target_feature]` functions, as the closed loop dispatches at run time;
//! `cargo bench` with `RUSTFLAGS="-C target-cpu=native"` builds all rows for the host.
use criterion::{criterion_group, criterion_main, Criterion};
use ftsc_core::numerics::math_lanes;
use std::hint::black_box;

const GROUPS: usize = 16;
type Groups = [[f64; 8]; GROUPS];

/// Deterministic inputs in [lo, hi) (xorshift64).
fn inputs(seed: u64, lo: f64, hi: f64) -> Groups {
    let mut s = seed;
    std::array::from_fn(|_| {
        std::array::from_fn(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
    })
}

/// One pass of each variant over the groups; `$body` maps `(y, x)` to a result.
macro_rules! variants {
    ($name:ident, |$y:ident, $x:ident| $body:expr) => {
        mod $name {
            use super::*;
            #[inline(always)]
            pub fn plain(ys: &Groups, xs: &Groups) {
                for ($y, $x) in ys.iter().zip(xs) {
                    black_box($body);
                }
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            pub fn avx2(ys: &Groups, xs: &Groups) {
                plain(ys, xs)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
            pub fn avx512(ys: &Groups, xs: &Groups) {
                plain(ys, xs)
            }
            #[cfg(not(target_arch = "x86_64"))]
            pub unsafe fn avx2(ys: &Groups, xs: &Groups) {
                plain(ys, xs)
            }
            #[cfg(not(target_arch = "x86_64"))]
            pub unsafe fn avx512(ys: &Groups, xs: &Groups) {
                plain(ys, xs)
            }
        }
    };
}
variants!(sin_cos_lanes, |_y, x| math_lanes::sin_cos_lanes(x));
variants!(sin_cos_scalar, |_y, x| x.map(math_lanes::sin_cos));
variants!(sin_cos_libm, |_y, x| x.map(libm::sincos));
variants!(asin_lanes, |_y, x| math_lanes::asin_lanes(x));
variants!(asin_scalar, |_y, x| x.map(math_lanes::asin));
variants!(asin_libm, |_y, x| x.map(libm::asin));
variants!(atan2_lanes, |y, x| math_lanes::atan2_lanes(y, x));
variants!(atan2_scalar, |y, x| std::array::from_fn::<f64, 8, _>(|i| { math_lanes::atan2(y[i], x[i]) }));
variants!(atan2_libm, |y, x| std::array::from_fn::<f64, 8, _>(|i| { libm::atan2(y[i], x[i]) }));

fn bench(c: &mut Criterion) {
    let pi = std::f64::consts::PI;
    let ang = inputs(1, -pi, pi);
    let unit = inputs(2, -1.0, 1.0);
    let ys = inputs(3, -10.0, 10.0);
    let xs = inputs(4, -10.0, 10.0);
    #[cfg(not(target_arch = "x86_64"))]
    let (has_avx2, has_avx512) = (false, false);
    #[cfg(target_arch = "x86_64")]
    let (has_avx2, has_avx512) = (
        std::is_x86_feature_detected!("avx2"),
        std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl"),
    );

    let mut g = c.benchmark_group(format!("{GROUPS}x8"));
    type Pass = fn(&Groups, &Groups);
    type Wide = unsafe fn(&Groups, &Groups);
    let rows: [(&str, &Groups, &Groups, Pass, Wide, Wide); 9] = [
        ("sin_cos lanes", &ang, &ang, sin_cos_lanes::plain, sin_cos_lanes::avx2, sin_cos_lanes::avx512),
        ("sin_cos scalar", &ang, &ang, sin_cos_scalar::plain, sin_cos_scalar::avx2, sin_cos_scalar::avx512),
        ("sin_cos libm", &ang, &ang, sin_cos_libm::plain, sin_cos_libm::avx2, sin_cos_libm::avx512),
        ("asin lanes", &unit, &unit, asin_lanes::plain, asin_lanes::avx2, asin_lanes::avx512),
        ("asin scalar", &unit, &unit, asin_scalar::plain, asin_scalar::avx2, asin_scalar::avx512),
        ("asin libm", &unit, &unit, asin_libm::plain, asin_libm::avx2, asin_libm::avx512),
        ("atan2 lanes", &ys, &xs, atan2_lanes::plain, atan2_lanes::avx2, atan2_lanes::avx512),
        ("atan2 scalar", &ys, &xs, atan2_scalar::plain, atan2_scalar::avx2, atan2_scalar::avx512),
        ("atan2 libm", &ys, &xs, atan2_libm::plain, atan2_libm::avx2, atan2_libm::avx512),
    ];
    for (name, ys, xs, plain, avx2, avx512) in rows {
        g.bench_function(name, |b| b.iter(|| plain(black_box(ys), black_box(xs))));
        // only the lane versions change with the vector width
        if !name.ends_with("lanes") {
            continue;
        }
        if has_avx2 {
            // SAFETY: AVX2 was detected on this CPU
            g.bench_function(format!("{name} avx2"), |b| b.iter(|| unsafe { avx2(black_box(ys), black_box(xs)) }));
        }
        if has_avx512 {
            // SAFETY: the AVX-512 features were detected on this CPU
            g.bench_function(format!("{name} avx512"), |b| b.iter(|| unsafe { avx512(black_box(ys), black_box(xs)) }));
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50);
    targets = bench
}
criterion_main!(benches);
