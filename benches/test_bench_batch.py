"""Metrics-only Monte Carlo of 1,000 `case2-do` runs (10 s at dt = 1e-3 each)
with the mass varied ±20 %: ftsc on 1 and 2 threads against a numba `prange`
version of the same loop, timed side by side in one run.

    pip install '.[bench]' && python -m pytest benches/test_bench_batch.py

The numba loop sets the plant's and the controller's mass together, so ftsc here
varies ``vehicle.m`` (both) to do the same work; varying ``plant.m`` (model
mismatch) costs the same.

The first three tests time each contender in its own rounds. On a shared machine
whose speed drifts over minutes that compares different moments, so the last test
also alternates them round by round (ftsc first in even rounds, numba first in odd
ones) and reports the median of the per-round speed-ups (``extra_info``).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pytest

import ftsc

N = 1000
VARY = {"vehicle.m": ftsc.relative(0.2)}
GROUP = "case2-do Monte Carlo, 1000 runs, metrics only"


@pytest.fixture(scope="module")
def numba_loop():
    numba_ftsc = pytest.importorskip("numba_ftsc", reason="numba is an optional bench dependency")
    numba_ftsc.warmup()
    return numba_ftsc


def _ftsc(threads: int):
    return ftsc.monte_carlo("case2-do", N, seed=0, vary=VARY, threads=threads, progress=False)


@pytest.mark.parametrize("threads", [1, 2])
def test_ftsc_batch(benchmark, threads):
    benchmark.group = GROUP
    res = benchmark.pedantic(_ftsc, args=(threads,), rounds=5, iterations=1, warmup_rounds=1)
    assert len(res) == N and res.failure_rate == 0.0
    benchmark.extra_info["runs_per_s"] = N / benchmark.stats.stats.median


def test_numba_prange_batch(benchmark, numba_loop):
    benchmark.group = GROUP
    masses = 0.625 * np.random.default_rng(0).uniform(0.8, 1.2, N)
    out = benchmark.pedantic(numba_loop.run_batch_mass, args=(masses,), rounds=5, iterations=1)
    assert out.shape == (N, 6)
    benchmark.extra_info["runs_per_s"] = N / benchmark.stats.stats.median


def test_paired_speedup_over_numba(benchmark, numba_loop):
    benchmark.group = GROUP + ", ftsc (2 threads) and numba alternating"
    # numba flies the masses ftsc draws, so both do the same runs (checked below)
    masses = _ftsc(2)["vehicle.m"]
    speedups: list[float] = []
    outputs: dict[str, object] = {}

    def timed(name, f) -> float:
        t0 = time.perf_counter()
        outputs[name] = f()
        return time.perf_counter() - t0

    def pair() -> None:
        order = [("ftsc", lambda: _ftsc(2)), ("numba", lambda: numba_loop.run_batch_mass(masses))]
        if len(speedups) % 2:
            order.reverse()
        took = {name: timed(name, f) for name, f in order}
        speedups.append(took["numba"] / took["ftsc"])

    benchmark.pedantic(pair, rounds=7, iterations=1, warmup_rounds=0)
    # the same work: the two independent loops agree on every run's final error and IAE
    res, numba_out = outputs["ftsc"], outputs["numba"]
    assert res.failure_rate == 0.0 and len(res) == N
    np.testing.assert_allclose(res.metric("final_error")[:, :3], numba_out[:, :3], atol=1e-8)
    np.testing.assert_allclose(res.metric("IAE")[:, :3], numba_out[:, 3:], rtol=1e-7)
    benchmark.extra_info["speedup_median"] = statistics.median(speedups)
    benchmark.extra_info["speedups"] = [round(x, 3) for x in speedups]
    print(
        f"\nftsc / numba runs/s, paired rounds: median {statistics.median(speedups):.2f}x, "
        f"each {', '.join(f'{x:.2f}' for x in speedups)}"
    )
