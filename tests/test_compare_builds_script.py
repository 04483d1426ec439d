"""benches/compare_builds.py: two copies of the extension loaded side by side,
timed alternately, and refused when their results differ."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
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
