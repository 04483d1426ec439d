"""One 10 s `case2-do` run (10,000 RK4 steps at dt = 1e-3, continuous mode):
the Rust core alone, `ftsc.simulate()` (Rust + Python front), and plain numba
`@njit` versions of the same loop, timed side by side in one run: the old
recording kernel (`numba_ftsc`) and the like-for-like kernels of
`numba_metrics` (metrics only against ftsc's metrics-only run, recording against
its recording run). `benches/like_for_like.py` times each pair alternately.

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


@pytest.fixture(scope="module")
def like_for_like():
    nm = pytest.importorskip("numba_metrics", reason="numba is an optional bench dependency")
    nm.warmup()
    return nm


def test_numba_metrics_only(benchmark, like_for_like):
    benchmark.group = "case2-do, one 10 s run"
    p = like_for_like.params()
    out = benchmark(like_for_like.run_metrics, p)
    # an independent kernel of docs/semantics.md: the metrics ftsc computes
    ref = _core.simulate(SCENARIO.to_json(), False)["metrics"]
    for i, name in enumerate(like_for_like.METRICS):
        np.testing.assert_allclose(out[i], ref[name], rtol=1e-7, atol=1e-12, err_msg=name)


def test_numba_recording_like_for_like(benchmark, like_for_like):
    benchmark.group = "case2-do, one 10 s run"
    p = like_for_like.params()
    data, _ = benchmark(like_for_like.run_recorded, p)
    ref = _core.simulate(SCENARIO.to_json())["data"]
    assert data.shape == ref.shape
    np.testing.assert_allclose(data, ref, rtol=1e-7, atol=1e-9)


# The Python front's share of a call: a changed scenario (`Scenario.replace`)
# and `simulate` with a field given, on a 0.01 s run whose ten steps cost next
# to nothing, beside the core's call alone (BENCHMARKS.md, "What a call costs
# besides its steps").
SHORT = SCENARIO.replace({"simulation.duration": 0.01})


def test_replace_one_field(benchmark):
    benchmark.group = "the Python front, a 0.01 s run"
    sc = benchmark(SCENARIO.replace, {"controller.position.alpha": 1.7})
    assert sc["controller.position.alpha"] == 1.7


def test_simulate_with_a_field(benchmark):
    benchmark.group = "the Python front, a 0.01 s run"
    res = benchmark(ftsc.simulate, "case2-do", simulation__duration=0.01)
    assert res.t[-1] == pytest.approx(0.01)


def test_core_only_short(benchmark):
    benchmark.group = "the Python front, a 0.01 s run"
    out = benchmark(_core.simulate, SHORT.to_json())
    assert out["data"].shape == (11, 48)
