"""benches/targets.py: issue #17's figures, and the verdict `like_for_like.py`
prints, on hand-made results whose verdicts are worked out here."""

from __future__ import annotations

from pathlib import Path

import pytest
import script_module

targets = script_module.load(Path(__file__).resolve().parents[1] / "benches" / "targets.py")


@pytest.mark.parametrize(
    ("vendor", "family", "model", "klass"),
    [
        ("GenuineIntel", 6, 85, "Skylake-SP"),  # Skylake-SP, Cascade Lake: the box
        ("GenuineIntel", 6, 143, "full-clock AVX-512"),  # Sapphire Rapids
        ("GenuineIntel", 6, 207, "full-clock AVX-512"),  # Emerald Rapids
        ("GenuineIntel", 6, 106, "other"),  # Ice Lake-SP: a class the issue does not name
        ("AuthenticAMD", 25, 1, "other"),  # Zen 3: four lanes of f64
        ("AuthenticAMD", 6, 85, "other"),  # the model number is Intel's only
        ("GenuineIntel", 15, 85, "other"),
    ],
)
def test_cpu_class(vendor, family, model, klass):
    assert targets.cpu_class(vendor, family, model) == klass


def _result(single_speedup=2.2, batch2=4.0, one_thread_s=2.0, two_threads_s=1.0, n_rows=None):
    """A result as like_for_like builds it: single rows (ftsc s, numba s,
    numba/ftsc), batch rows (ftsc s, numba s, ftsc/numba runs/s)."""
    return {
        "single": {
            "metrics only": (0.008, 0.008 * single_speedup, single_speedup),
            "recording": (0.008, 0.008 * single_speedup, single_speedup),
        },
        "batch": {1: (one_thread_s, 5.0, 2.5), 2: (two_threads_s, 2.5, batch2)},
        "scaling": {"n": n_rows if n_rows is not None else [(1_000, 400.0, 380.0), (100_000, 400.0, 390.0)]},
    }


def _by_figure(rows):
    return {r.figure.split(":")[0]: r for r in rows}


def test_every_figure_met_on_skylake_sp():
    rows = targets.verdict(_result(), "Skylake-SP", peak_mb=80.0)
    assert [r.met for r in rows] == [True] * 6
    # ftsc at 1/2.2 of numba's time
    assert rows[0].measured == "0.45×"


@pytest.mark.parametrize(("speedup", "met"), [(2.0, True), (1.96, False)])
def test_single_run_target_is_half_the_time(speedup, met):
    # numba/ftsc = 2.0 is ftsc at exactly 0.5× the time: met; 1/1.96 = 0.51×: not
    rows = targets.verdict(_result(single_speedup=speedup), "Skylake-SP")
    assert rows[0].met is met and rows[1].met is met


@pytest.mark.parametrize(
    ("klass", "ratio", "met"),
    [
        ("Skylake-SP", 3.5, True),
        ("Skylake-SP", 3.4, False),
        ("full-clock AVX-512", 4.0, False),
        ("full-clock AVX-512", 6.1, True),
        ("other", 2.7, None),  # no batch figure for this class: neither met nor failed
    ],
)
def test_batch_target_by_class(klass, ratio, met):
    row = _by_figure(targets.verdict(_result(batch2=ratio), klass))["batch, 2 threads"]
    assert row.met is met
    assert f"{ratio:.2f}×" == row.measured


@pytest.mark.parametrize(("one", "two", "met"), [(2.0, 1.0, True), (1.9, 1.0, True), (1.8, 1.0, False)])
def test_two_threads_against_one(one, two, met):
    # from the batch pairs' medians when the run has no alternated pair
    row = _by_figure(targets.verdict(_result(one_thread_s=one, two_threads_s=two), "other"))["batch"]
    assert row.met is met
    assert row.measured == f"{one / two:.2f}×"


def test_two_threads_against_one_alternated_pair_wins():
    # medians 2.0 s and 1.0 s, but per round 2 threads took 0.55 of 1 thread's
    # time: 1/0.55 = 1.82×, not met, whatever the medians say
    result = _result(one_thread_s=2.0, two_threads_s=1.0) | {"threads": (2.0, 1.0, 0.55)}
    row = _by_figure(targets.verdict(result, "other"))["batch"]
    assert row.met is False and row.measured == "1.82×"


def test_flat_runs_per_second():
    # N = 100 at 350 runs/s next to 400 at N = 100,000: 0.875, off by 12.5 %
    off = [(1_000, 400.0, 380.0), (100_000, 400.0, 350.0)]
    row = _by_figure(targets.verdict(_result(n_rows=off), "other"))["runs/s flat from N = 100 to N = 100,000"]
    assert row.met is False and "N = 100,000: 0.88" in row.measured
    # within 10 % but only up to N = 10,000: not yet the figure
    short = [(1_000, 400.0, 380.0), (10_000, 400.0, 370.0)]
    row = _by_figure(targets.verdict(_result(n_rows=short), "other"))["runs/s flat from N = 100 to N = 100,000"]
    assert row.met is None and "N = 10,000: 0.93" in row.measured
    # a larger N slower than N = 100 counts the same way: 436 / 400 = 1.09, within
    high = [(100_000, 400.0, 436.0)]
    assert _by_figure(targets.verdict(_result(n_rows=high), "other"))["runs/s flat from N = 100 to N = 100,000"].met


def test_flatness_while_the_machine_drifts_is_no_verdict():
    flat = "runs/s flat from N = 100 to N = 100,000"
    # N = 100,000 at 0.76 of N = 100, but the six batches of 100 around it ran
    # at 274-363 runs/s (median 330): 27 % apart, more than the 10 % measured
    drifting = [(1_000, 400.0, 390.0, 380.0, 400.0), (100_000, 434.0, 330.0, 274.0, 363.0)]
    row = _by_figure(targets.verdict(_result(n_rows=drifting), "other"))[flat]
    assert row.met is None
    assert "N = 100,000: 0.76" in row.measured and "differ by 27 %" in row.measured
    # the same drift around a flat result is no verdict either
    row = _by_figure(targets.verdict(_result(n_rows=[(100_000, 330.0, 330.0, 274.0, 363.0)]), "other"))[flat]
    assert row.met is None
    # batches of 100 within 10 % of each other: the ratio decides, both ways
    steady = [(100_000, 400.0, 350.0, 340.0, 370.0)]  # 30 / 350 = 8.6 % apart
    assert _by_figure(targets.verdict(_result(n_rows=steady), "other"))[flat].met is False
    steady = [(100_000, 360.0, 350.0, 340.0, 370.0)]
    assert _by_figure(targets.verdict(_result(n_rows=steady), "other"))[flat].met is True


def test_peak_memory_and_skipped_parts():
    rows = _by_figure(targets.verdict({}, "Skylake-SP", peak_mb=250.0))
    assert rows["peak memory, 100,000 metrics-only runs"].met is False
    # a run that skipped the pairs and the scaling table measured nothing else
    assert all(r.met is None and r.measured == "not measured" for k, r in rows.items() if not k.startswith("peak"))


def test_markdown_counts():
    rows = targets.verdict(_result(batch2=3.0), "Skylake-SP")  # batch not met, memory not measured
    text = targets.markdown(rows, "Skylake-SP")
    assert text.count("**not met**") == 1
    assert text.endswith("4 met, 1 not met, 1 not measured or without a target here")
    assert text.splitlines()[0].startswith("| issue #17, CPU class Skylake-SP |")
