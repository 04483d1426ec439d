"""One 10 s `case2-do` run (10,000 RK4 steps at dt = 1e-3, continuous mode):
the Rust core alone, `ftsc.simulate()` (Rust + Python front), and a plain numba
`@njit` version of the same loop, timed side by side in one run.

    pip install '.[bench]' && python -m pytest benches/test_bench_simulate.py
"""

from __future__ import annotations

import numpy as np
import pytest

import ftsc
from ftsc import _core

SCENARIO = ftsc.Scenario.builtin("case2-do")


@pytest.fixture(scope="module")
def numba_loop():
    numba_ftsc = pytest.importorskip("numba_ftsc", reason="numba is an optional bench dependency")
    numba_ftsc.warmup()
    return numba_ftsc


def test_core_only(benchmark):
    benchmark.group = "case2-do, one 10 s run"
    text = SCENARIO.to_json()
    out = benchmark(_core.simulate, text)
    assert out["data"].shape == (10_001, 48)


def test_simulate(benchmark):
    benchmark.group = "case2-do, one 10 s run"
    res = benchmark(ftsc.simulate, "case2-do")
    assert res.success


def test_simulate_metrics_only_core(benchmark):
    benchmark.group = "case2-do, one 10 s run"
    text = SCENARIO.to_json()
    out = benchmark(_core.simulate, text, False)
    assert out["data"].shape == (0, 48)


def test_numba(benchmark, numba_loop):
    benchmark.group = "case2-do, one 10 s run"
    out = benchmark(numba_loop.run_case2_do)
    # the same loop: same trajectory to round-off
    ref = ftsc.simulate("case2-do")
    assert np.max(np.abs(out["position"] - ref.position)) < 1e-9
