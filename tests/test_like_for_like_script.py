"""benches/like_for_like.py's own logic, without numba (its kernels are stubbed):
the CPU class it reads, and the peak-memory figure measured in a process of its
own, whose failure loses none of the numbers measured before it."""

from __future__ import annotations

import subprocess
import sys
import types
from pathlib import Path

import pytest
import script_module

BENCHES = Path(__file__).resolve().parents[1] / "benches"


@pytest.fixture
def lfl(monkeypatch):
    # the script imports numba and the numba kernels at the top; neither is
    # needed for what is tested here (the test extra does not install numba)
    monkeypatch.setitem(sys.modules, "numba", types.ModuleType("numba"))
    monkeypatch.setitem(sys.modules, "numba_metrics", types.ModuleType("numba_metrics"))
    monkeypatch.syspath_prepend(str(BENCHES))
    return script_module.load(BENCHES / "like_for_like.py", "like_for_like_under_test")


def test_cpu_class_from_cpuinfo(lfl, monkeypatch):
    monkeypatch.setattr(
        lfl, "cpu_fields", lambda: {"vendor_id": "GenuineIntel", "cpu family": "6", "model": "85", "flags": "avx512f"}
    )
    assert lfl.cpu_class() == "Skylake-SP"
    monkeypatch.setattr(lfl, "cpu_fields", lambda: {})
    assert lfl.cpu_class() == "other"


def test_peak_memory_in_a_process_of_its_own(lfl, capsys):
    ballast = b"\x01" * (300 * 2**20)  # resident here; the figure must not include it
    peak = lfl.peak_memory(200)
    assert peak is not None and peak < 200, capsys.readouterr().out
    assert "200 runs of 1 s" in capsys.readouterr().out
    assert len(ballast) == 300 * 2**20


def test_peak_memory_failure_is_reported_not_raised(lfl, monkeypatch, capsys):
    def failing(args, **kwargs):
        return subprocess.CompletedProcess(args, 1, stdout="", stderr="MemoryError: out of memory")

    monkeypatch.setattr(lfl.subprocess, "run", failing)
    assert lfl.peak_memory(200) is None
    err = capsys.readouterr().err
    assert "peak_memory.py failed (exit 1)" in err and "MemoryError" in err
