//! `n` vehicles on lanes: one lane when `n = 1`, else blocks of [`BLOCK`] lanes,
//! the last block padded with copies of the last vehicle (computed, never
//! returned). Lanes are independent, so a vehicle's bits do not depend on its
//! neighbours or on `n`.

use crate::error::{Error, Result};
use crate::numerics::lanes::F;
use crate::scenario::Scenario;
use crate::simulation::block::same_lanes;
use crate::simulation::closed_loop::DIVERGENCE_LIMIT;

pub(crate) use crate::simulation::block::BLOCK;

/// Number of blocks of `N` lanes that hold `n` vehicles.
pub(crate) fn n_blocks<const N: usize>(n: usize) -> usize {
    n.div_ceil(N)
}

/// Vehicle of lane `k` of block `b` (the padding repeats the last vehicle).
#[inline(always)]
pub(crate) fn vehicle<const N: usize>(n: usize, b: usize, k: usize) -> usize {
    (b * N + k).min(n - 1)
}

/// The scenarios of block `b`.
pub(crate) fn block_scenarios<const N: usize>(scs: &[Scenario], b: usize) -> [&Scenario; N] {
    std::array::from_fn(|k| &scs[vehicle::<N>(scs.len(), b, k)])
}

/// Block `b`'s lanes of a flat `n × W` array.
#[inline(always)]
pub(crate) fn gather<const N: usize, const W: usize>(flat: &[f64], n: usize, b: usize) -> [F<N>; W] {
    std::array::from_fn(|j| F::from_fn(|k| flat[W * vehicle::<N>(n, b, k) + j]))
}

/// Writes block `b`'s lanes of `values` (width `W`) into a flat `n × W` array,
/// padding lanes left out.
#[inline(always)]
pub(crate) fn scatter<const N: usize, const W: usize>(values: &[F<N>; W], flat: &mut [f64], n: usize, b: usize) {
    for k in 0..N {
        let i = b * N + k;
        if i < n {
            for j in 0..W {
                flat[W * i + j] = values[j].0[k];
            }
        }
    }
}

/// The scenarios of a stepper: at least one, valid, all of one structure.
pub(crate) fn check_scenarios(scs: &[Scenario]) -> Result<()> {
    let first = scs.first().ok_or_else(|| Error::config("n", 0, "must be >= 1 (at least one vehicle)"))?;
    for (i, sc) in scs.iter().enumerate() {
        sc.validate().map_err(|e| match e {
            Error::Config { path, value, allowed } => {
                Error::Config { path: format!("vehicle {i}: {path}"), value, allowed }
            }
            other => other,
        })?;
        if !same_lanes(first, sc) {
            return Err(Error::config(
                format!("vehicle {i}"),
                &sc.name,
                "must have the structure of vehicle 0 (controller kind, plant model, reference kind, dt, control \
                 rate, switches); values may differ",
            ));
        }
    }
    Ok(())
}

/// A flat array of `n × width` finite numbers, or an error naming it.
pub(crate) fn check_array(name: &str, values: &[f64], n: usize, width: usize) -> Result<()> {
    if values.len() != n * width {
        return Err(Error::config(
            name,
            format!("[{} values]", values.len()),
            format!("must have shape ({n}, {width}): {} values", n * width),
        ));
    }
    if let Some(at) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::config(format!("{name}[{}][{}]", at / width, at % width), values[at], "must be finite"));
    }
    Ok(())
}

/// A flat array of rows of `width` numbers each within the plant's range
/// `±DIVERGENCE_LIMIT` (docs/semantics.md §21), or an error naming the first
/// that is not. The controller stepped by a caller checks what it is given
/// against it: beyond it no plant of ftsc's is, and from about 1e154 (where
/// squares overflow) the commands are no longer finite.
pub(crate) fn check_within(name: &str, values: &[f64], width: usize) -> Result<()> {
    if let Some(at) = values.iter().position(|v| v.abs() > DIVERGENCE_LIMIT) {
        return Err(Error::config(
            format!("{name}[{}][{}]", at / width, at % width),
            values[at],
            "must be within ±1e12, the range the plant stops a vehicle at (docs/semantics.md §21)",
        ));
    }
    Ok(())
}

/// How many threads the blocks of a step are spread over: `1` serial, `0` all
/// cores (rayon's global pool), else a pool of that size. Blocks are
/// independent, so the bits do not depend on it.
#[derive(Clone, Debug)]
pub(crate) struct Threads {
    count: usize,
    pool: Option<std::sync::Arc<rayon::ThreadPool>>,
}

/// Most threads a stepper may be asked to start.
pub const MAX_THREADS: usize = 1024;

impl Default for Threads {
    /// The caller's thread.
    fn default() -> Self {
        Self { count: 1, pool: None }
    }
}

impl Threads {
    pub(crate) fn new(count: usize) -> Result<Self> {
        if count > MAX_THREADS {
            return Err(Error::config("threads", count, format!("must be at most {MAX_THREADS} (0: all cores)")));
        }
        let pool = if count > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(count)
                .build()
                .map_err(|e| Error::config("threads", count, format!("could not start the thread pool: {e}")))?;
            Some(std::sync::Arc::new(pool))
        } else {
            None
        };
        Ok(Self { count, pool })
    }

    /// Runs `work(first block index, blocks)` over chunks of `blocks`.
    pub(crate) fn for_chunks<T: Send>(&self, blocks: &mut [T], work: impl Fn(usize, &mut [T]) + Sync) {
        use rayon::prelude::*;
        let threads = match (self.count, &self.pool) {
            (1, _) => 1,
            (0, _) => rayon::current_num_threads(),
            (_, Some(p)) => p.current_num_threads(),
            _ => 1,
        };
        if threads <= 1 || blocks.len() < 2 {
            return work(0, blocks);
        }
        // a few chunks per thread: even finishing without a chunk per block
        let per = blocks.len().div_ceil(4 * threads).max(1);
        let run = |blocks: &mut [T]| blocks.par_chunks_mut(per).enumerate().for_each(|(c, chunk)| work(c * per, chunk));
        match &self.pool {
            Some(pool) => pool.install(|| run(blocks)),
            None => run(blocks),
        }
    }
}
