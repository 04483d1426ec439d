"""benches/compare_builds.py: two copies of the extension loaded side by side,
timed alternately, and refused when their results differ."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import script_module

import ftsc

SCRIPT = Path(__file__).resolve().parents[1] / "benches" / "compare_builds.py"


def test_two_copies_of_the_installed_build(tmp_path):
    # the same build twice: loaded as two modules, the same bits, both timed
    for name in ("old.so", "new.so"):
        shutil.copy(ftsc._core.__file__, tmp_path / name)
    builds = [str(tmp_path / "old.so"), str(tmp_path / "new.so")]
    options = ["--rounds", "2", "--reps", "2", "--durations", "0.01,0.1"]
    out = subprocess.run([sys.executable, str(SCRIPT), *builds, *options], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rows = re.findall(r"^\| (0\.01|0\.1) s \| [\d,]+ µs \| [\d,]+ µs \| \*\*(\d\.\d{3})×\*\* \|$", out.stdout, re.M)
    assert [r[0] for r in rows] == ["0.01", "0.1"], out.stdout


def test_a_missing_build_is_named(tmp_path):
    out = subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path / "nope.so"), ftsc._core.__file__],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2 and "nope.so: no such file" in out.stderr


def test_builds_that_differ_are_refused():
    script = script_module.load(SCRIPT)
    text = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.01}).to_json()
    real = ftsc._core
    assert script.same_bits(real, real, text)

    def off_by_an_ulp(text, record=True):
        out = real.simulate(text, record)
        if record:
            out["data"] = out["data"].copy()
            out["data"][-1, 0] = np.nextafter(out["data"][-1, 0], np.inf)  # the last t
        return out

    assert not script.same_bits(real, SimpleNamespace(simulate=off_by_an_ulp), text)


def test_against_numba_rotates_and_pairs_by_round(monkeypatch):
    # a fake clock that each call advances: numba takes 10, build a 4 then 6,
    # build b always 5; per round a/numba is 0.4 or 0.6 (median of four: 0.5)
    script = script_module.load(SCRIPT)
    clock = [0.0]
    order = []
    a_times = iter([4.0, 6.0, 4.0, 6.0])

    def call(label, dt):
        def f(*_):
            order.append(label)
            clock[0] += dt() if callable(dt) else dt
            return {}

        return f

    fake_nm = SimpleNamespace(warmup=lambda: None, params=lambda: None, run_metrics=call("numba", 10.0))
    monkeypatch.setitem(sys.modules, "numba_metrics", fake_nm)
    monkeypatch.setattr(time, "perf_counter", lambda: clock[0])
    builds = {
        "a": SimpleNamespace(simulate=call("a", lambda: next(a_times))),
        "b": SimpleNamespace(simulate=call("b", 5.0)),
    }
    rows = script.against_numba(builds, "{}", 4)
    assert order == ["numba", "a", "b", "a", "b", "numba", "b", "numba", "a", "numba", "a", "b"]
    assert rows["numba"] == (10.0, 1.0)
    assert rows["a"] == (5.0, 0.5) and rows["b"] == (5.0, 0.5)
