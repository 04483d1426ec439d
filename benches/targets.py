"""Issue #17's figures, and a verdict of one `like_for_like.py` run against them.

The issue sets some figures for every CPU (single runs, two threads, flat runs/s,
peak memory) and the batch figure by CPU class: at least 6× numba's `prange`
runs/s on a CPU whose AVX-512 runs at full clock (Sapphire Rapids class), at
least 3.5× on a Skylake-SP / Cascade Lake class CPU, and nothing for other CPUs
(a core with four lanes of `f64`, such as Zen 3, is in neither class). This
module holds those figures and compares a run's numbers with them, so that
whoever measures on a box of either class reads the verdict off the run instead
of off BENCHMARKS.md. It needs neither numba nor ftsc.
"""

from __future__ import annotations

from dataclasses import dataclass

# Intel family 6 models of the two classes the issue names. Full-clock AVX-512:
# Sapphire Rapids (143), Emerald Rapids (207), Granite Rapids (173, 174).
# Skylake-SP and Cascade Lake share model 85 (Cooper Lake too).
FULL_CLOCK_AVX512 = {143, 207, 173, 174}
SKYLAKE_SP = {85}

BATCH_TARGET = {"full-clock AVX-512": 6.0, "Skylake-SP": 3.5}
SINGLE_TARGET = 0.5  # at most this fraction of the numba kernel's time
THREADS_TARGET = 1.9  # 2 threads' runs/s against 1 thread's, at least
FLAT_TOLERANCE = 0.10  # runs/s at N = 100 within this of every larger N
PEAK_MB_TARGET = 200.0  # 100,000 metrics-only runs, less than this
FLAT_UP_TO = 100_000


def cpu_class(vendor: str, family: int, model: int) -> str:
    """The issue's class of a CPU from /proc/cpuinfo's `vendor_id`, `cpu family`
    and `model`: "full-clock AVX-512", "Skylake-SP" or "other"."""
    if vendor == "GenuineIntel" and family == 6:
        if model in FULL_CLOCK_AVX512:
            return "full-clock AVX-512"
        if model in SKYLAKE_SP:
            return "Skylake-SP"
    return "other"


@dataclass(frozen=True)
class Row:
    """One figure: what it is, the measured value as text, the target as text,
    and whether it is met (None: not measured, or no target for this class)."""

    figure: str
    measured: str
    target: str
    met: bool | None


def verdict(result: dict, klass: str, peak_mb: float | None = None) -> list[Row]:
    """The issue's figures against `result`, the dictionary `like_for_like.main`
    builds (`single`: name → (ftsc s, numba s, numba/ftsc per round);
    `batch`: threads → (ftsc s, numba s, ftsc/numba runs/s per round);
    `threads`: (1 thread s, 2 threads s, 2/1 time per round), alternated;
    `scaling` with `n` rows (N, runs/s, runs/s at N = 100 next to it, and
    optionally the slowest and fastest of those batches of 100)). Parts the run
    skipped, and flatness measured while the machine's speed moved by more than
    the tolerance, give rows that are not met and not failed (`met` None)."""
    rows: list[Row] = []
    single = result.get("single")
    for name in ("metrics only", "recording"):
        if single and name in single:
            share = 1.0 / single[name][2]
            rows.append(
                Row(
                    f"one run, {name}: ftsc / numba time",
                    f"{share:.2f}×",
                    f"≤ {SINGLE_TARGET}×",
                    share <= SINGLE_TARGET,
                )
            )
        else:
            rows.append(Row(f"one run, {name}: ftsc / numba time", "not measured", f"≤ {SINGLE_TARGET}×", None))

    batch = result.get("batch")
    target = BATCH_TARGET.get(klass)
    label = "batch, 2 threads: ftsc / numba `prange` runs/s"
    if batch and 2 in batch:
        ratio = batch[2][2]
        if target is None:
            rows.append(Row(label, f"{ratio:.2f}×", f"none for this CPU class ({klass})", None))
        else:
            rows.append(Row(label, f"{ratio:.2f}×", f"≥ {target}× ({klass})", ratio >= target))
    else:
        rows.append(Row(label, "not measured", f"≥ {target}× ({klass})" if target else "none for this CPU class", None))

    label = "batch: 2 threads / 1 thread, ftsc runs/s"
    threads = result.get("threads")
    if threads or (batch and 1 in batch and 2 in batch):
        # the alternated pair where the run has it, else the batch pairs' medians
        speedup = 1.0 / threads[2] if threads else batch[1][0] / batch[2][0]
        rows.append(Row(label, f"{speedup:.2f}×", f"≥ {THREADS_TARGET}×", speedup >= THREADS_TARGET))
    else:
        rows.append(Row(label, "not measured", f"≥ {THREADS_TARGET}×", None))

    n_rows = (result.get("scaling") or {}).get("n") or []
    label = f"runs/s flat from N = 100 to N = {FLAT_UP_TO:,}"
    flat_target = f"N = 100 within {FLAT_TOLERANCE:.0%} of every N"
    if n_rows:
        ratios = [(row[0], row[2] / row[1]) for row in n_rows]
        worst_n, worst = max(ratios, key=lambda r: abs(r[1] - 1.0))
        largest = max(n for n, _ in ratios)
        measured = f"N = 100 / N = {worst_n:,}: {worst:.2f} (the farthest from 1, N up to {largest:,})"
        ok = abs(worst - 1.0) <= FLAT_TOLERANCE
        # within the tolerance short of 100,000 runs is not yet the figure
        met = False if not ok else (True if largest >= FLAT_UP_TO else None)
        # batches of 100 around a larger one that differ by more than the
        # tolerance: the machine's speed moved by more than the figure measures
        drift = max(((row[4] - row[3]) / row[2] for row in n_rows if len(row) == 5), default=0.0)
        if drift > FLAT_TOLERANCE:
            measured += (
                f"; the batches of 100 around it differ by {drift * 100:.0f} %: the machine's drift, not a verdict"
            )
            met = None
        rows.append(Row(label, measured, flat_target, met))
    else:
        rows.append(Row(label, "not measured", flat_target, None))

    label = "peak memory, 100,000 metrics-only runs"
    if peak_mb is None:
        rows.append(Row(label, "not measured", f"< {PEAK_MB_TARGET:.0f} MB", None))
    else:
        rows.append(Row(label, f"{peak_mb:.0f} MB", f"< {PEAK_MB_TARGET:.0f} MB", peak_mb < PEAK_MB_TARGET))
    return rows


def markdown(rows: list[Row], klass: str) -> str:
    """The verdict as a Markdown table, with a line of what is met."""
    mark = {True: "met", False: "**not met**", None: "—"}
    lines = [
        f"| issue #17, CPU class {klass} | measured | target | |",
        "|---|---|---|---|",
        *(f"| {r.figure} | {r.measured} | {r.target} | {mark[r.met]} |" for r in rows),
    ]
    met = sum(r.met is True for r in rows)
    failed = sum(r.met is False for r in rows)
    lines.append(f"\n{met} met, {failed} not met, {len(rows) - met - failed} not measured or without a target here")
    return "\n".join(lines)
