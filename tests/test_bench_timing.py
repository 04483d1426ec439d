"""benches/timing.py: the bench scripts' turns (rotated, paired) on a fake
clock, and the pin to one core."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest
import script_module

timing = script_module.load(Path(__file__).resolve().parents[1] / "benches" / "timing.py", "bench_timing")


def _clocked(monkeypatch, durations: dict[str, list[float]], order: list[str]):
    """Calls that advance a fake clock by their next duration and log their name."""
    clock = [0.0]
    monkeypatch.setattr(time, "perf_counter", lambda: clock[0])
    left = {name: iter(d) for name, d in durations.items()}

    def call(name):
        def f():
            order.append(name)
            clock[0] += next(left[name])

        return f

    return {name: call(name) for name in durations}


def test_rotated_turns_the_order_each_round(monkeypatch):
    order: list[str] = []
    calls = _clocked(monkeypatch, {"x": [1, 2, 3], "y": [4, 5, 6], "z": [7, 8, 9]}, order)
    times = timing.rotated(calls, 3)
    assert order == ["x", "y", "z", "y", "z", "x", "z", "x", "y"]
    assert times == {"x": [1, 2, 3], "y": [4, 5, 6], "z": [7, 8, 9]}


def test_paired_medians_and_ratio_per_round(monkeypatch):
    # b/a per round: 2, 3, 0.5; the medians of a and b alone would give 4/2 = 2
    order: list[str] = []
    calls = _clocked(monkeypatch, {"a": [1, 2, 8], "b": [2, 6, 4]}, order)
    assert timing.paired(calls["a"], calls["b"], 3) == (2, 4, 2)
    assert order == ["a", "b", "b", "a", "a", "b"]
    order.clear()
    calls = _clocked(monkeypatch, {"a": [1, 2, 8], "b": [3, 6, 4]}, order)
    assert timing.paired(calls["a"], calls["b"], 3)[2] == 3


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="pins by sched_setaffinity")
def test_one_core_pins_this_thread_and_those_it_starts():
    # this thread, and a thread started while pinned (as ftsc's kept thread is
    # at the first call), on one CPU; all of them again afterwards
    before = os.sched_getaffinity(0)
    seen = []
    with timing.one_core() as cpu:
        assert os.sched_getaffinity(0) == {cpu} and cpu in before
        t = threading.Thread(target=lambda: seen.append(os.sched_getaffinity(0)))
        t.start()
        t.join()
    assert seen == [{cpu}]
    assert os.sched_getaffinity(0) == before
