"""ftsc against numba, like for like (issue #17), and how ftsc's cost grows.

    pip install '.[bench]' && python benches/like_for_like.py            # ~15 min on Skylake-SP, ~4 on Zen 3
    python benches/like_for_like.py --quick                               # ~4 min on Skylake-SP, fewer rounds
    python benches/like_for_like.py --full                                # N up to 100,000 too
    python benches/like_for_like.py --skip-pairs                          # the scaling table alone
    python benches/like_for_like.py --full --peak-memory                  # every figure of the issue

Pairs, each timed alternately in this one process (the order swapped every round,
so both see the machine in the same state), the median of the per-round ratios
reported beside each side's median time:

- **metrics only, one run**: ``_core.simulate(scenario, record=False)`` against
  ``numba_metrics.run_metrics`` — neither records, both compute the 48 metrics;
- **recording, one run**: ``_core.simulate(scenario)`` (48 signals at every step)
  against ``numba_metrics.run_recorded`` (the same 48 columns, preallocated);
- **metrics-only batches** (``--batch-n``, 400 runs by default) with the mass ±20 %:
  ``ftsc.monte_carlo`` against ``numba_metrics.batch_metrics`` (``prange``), on 1
  and 2 threads each (``numba.set_num_threads``);
- **two threads against one**: the same ftsc batch on 1 thread and on 2;
- **the rigid body in wind against the paper plant**: the same batches on issue
  #5's rigid body (drag, rotor inertia, motor lag, Dryden wind), ftsc against
  ftsc, 1 and 2 threads.

Both sides do the same work: the script first checks that the kernels' metrics
agree with ftsc's (they follow docs/semantics.md independently). Then the scaling
table: ftsc's time against duration, ``record_every``, N and threads; the runs/s
of each N are timed between batches of N = 100 (three before, three after), so
that "flat from N = 100 on" compares neighbours.

Prints Markdown (the tables of BENCHMARKS.md), then the verdict against issue
#17's figures for this CPU's class (``targets.py``; ``--peak-memory`` runs
``peak_memory.py`` for 100,000 runs in a process of its own for the memory
figure), and, with ``--json PATH``, the raw numbers and the verdict.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
# as benches/conftest.py: numba's OpenMP threads would otherwise spin after each
# prange region and steal the cores from whatever is timed next
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numba
import numba_metrics as nm
import targets
from timing import one_core, paired

import ftsc
from ftsc import _core

BASE = ftsc.Scenario.builtin("case2-do")
VARY = {"vehicle.m": ftsc.relative(0.2)}  # plant and controller, as the kernel's batch


def cpu_fields() -> dict[str, str]:
    """The first processor's fields of /proc/cpuinfo (empty where there is none)."""
    fields: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            k, _, v = line.partition(":")
            fields.setdefault(k.strip(), v.strip())
    except OSError:
        pass
    return fields


def cpu() -> str:
    fields = cpu_fields()
    if not fields:
        return platform.processor()
    flags = fields.get("flags", "").split()
    simd = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE2"
    return f"{fields.get('model name', '?')} (family {fields.get('cpu family')} model {fields.get('model')}, {simd})"


def cpu_class() -> str:
    """This CPU's class for issue #17's batch figure (targets.cpu_class)."""
    fields = cpu_fields()
    try:
        family, model = int(fields["cpu family"]), int(fields["model"])
    except (KeyError, ValueError):
        return "other"
    return targets.cpu_class(fields.get("vendor_id", ""), family, model)


def peak_memory(n: int = 100_000) -> float | None:
    """Peak RSS in MB of `n` metrics-only runs, by peak_memory.py in a process of
    its own (this one's peak holds the numba kernels and every batch before);
    None, with the reason on stderr, if that process fails, so that the numbers
    measured before it are still printed and written."""
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("peak_memory.py")), str(n), "1.0"],
        capture_output=True,
        text=True,
    )
    print(proc.stdout.strip())
    found = re.search(r"peak RSS (\d+) MB", proc.stdout)
    if proc.returncode != 0 or found is None:
        print(f"peak_memory.py failed (exit {proc.returncode}): {proc.stderr.strip()[-500:]}", file=sys.stderr)
        return None
    return float(found.group(1))


def check_agreement() -> float:
    """The kernels compute what ftsc computes: largest relative difference of the
    metrics (single run, recorded and not, and a small batch)."""
    p = nm.params()
    ref = _core.simulate(BASE.to_json(), False)["metrics"]
    got = nm.run_metrics(p)
    data, rec = nm.run_recorded(p)
    ftsc_rec = _core.simulate(BASE.to_json())
    worst = 0.0
    for i, name in enumerate(nm.METRICS):
        for mine in (got[i], rec[i]):
            both = np.isfinite(ref[name])
            if not np.array_equal(both, np.isfinite(mine)):
                raise SystemExit(f"{name}: NaN pattern differs: ftsc {ref[name]} numba {mine}")
            scale = np.maximum(np.abs(ref[name][both]), 1e-9)
            worst = max(worst, float(np.max(np.abs(mine[both] - ref[name][both]) / scale, initial=0.0)))
    # the recorded rows too: the trajectory (columns 1-12) and the controls
    scale = np.maximum(np.abs(ftsc_rec["data"]), 1.0)
    worst = max(worst, float(np.max(np.abs(data - ftsc_rec["data"]) / scale)))
    mc = ftsc.monte_carlo(BASE, 16, seed=0, vary=VARY, progress=False)
    out = nm.batch_metrics(p, mc["vehicle.m"])
    iae = mc.metric("IAE")
    worst = max(worst, float(np.max(np.abs(out[:, 0, :] - iae) / np.maximum(np.abs(iae), 1e-9))))
    if worst > 1e-6:
        raise SystemExit(f"the numba kernels disagree with ftsc: relative difference {worst:.2e}")
    return worst


def single_pairs(rounds: int) -> dict[str, tuple[float, float, float]]:
    text = BASE.to_json()
    p = nm.params()
    return {
        "metrics only": paired(lambda: _core.simulate(text, False), lambda: nm.run_metrics(p), rounds),
        "recording": paired(lambda: _core.simulate(text), lambda: nm.run_recorded(p), rounds),
    }


def batch_pairs(n: int, rounds: int) -> dict[int, tuple[float, float, float]]:
    masses = ftsc.monte_carlo(BASE, n, seed=0, vary=VARY, progress=False)["vehicle.m"]
    p = nm.params()
    out = {}
    for threads in (1, 2):
        numba.set_num_threads(threads)
        out[threads] = paired(
            lambda: ftsc.monte_carlo(BASE, n, seed=0, vary=VARY, threads=threads, progress=False),  # noqa: B023
            lambda: nm.batch_metrics(p, masses),
            rounds,
        )
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return out


# issue #5's rigid body: drag, rotor inertia, motor lag, 5 m/s mean wind with
# moderate Dryden turbulence (as rust/ftsc-bench/benches/closed_loop.rs)
RIGID_WIND = {
    "plant.model": "rigid-body",
    "plant.rotor_inertia": 6e-6,
    "plant.drag_linear": [0.1, 0.1, 0.15],
    "plant.drag_quadratic": 0.01,
    "actuators.time_constant": 0.03,
    "wind.mean": [5.0, 0.0, 0.0],
    "wind.turbulence.intensity": "moderate",
}


def thread_pair(n: int, rounds: int) -> tuple[float, float, float]:
    """ftsc's metrics-only batch on 1 thread against 2, alternated: median seconds
    of each and the median per-round speed-up. Taken from the batch pairs'
    medians instead, the two thread counts would be timed minutes apart, and
    this box's speed drifts by more than the figure's margin in that time."""
    return paired(
        lambda: ftsc.monte_carlo(BASE, n, seed=0, vary=VARY, threads=1, progress=False),
        lambda: ftsc.monte_carlo(BASE, n, seed=0, vary=VARY, threads=2, progress=False),
        rounds,
    )


def rigid_pairs(n: int, rounds: int) -> dict[int, tuple[float, float, float]]:
    """Metrics-only batches on the paper plant against the rigid body in wind, the
    same samples, alternated: median seconds of each and of rigid/paper per round."""
    windy = BASE.replace(RIGID_WIND)
    return {
        threads: paired(
            lambda: ftsc.monte_carlo(BASE, n, seed=0, vary=VARY, threads=threads, progress=False),  # noqa: B023
            lambda: ftsc.monte_carlo(windy, n, seed=0, vary=VARY, threads=threads, progress=False),  # noqa: B023
            rounds,
        )
        for threads in (1, 2)
    }


def flatness(sizes: tuple[int, ...], rounds: int) -> list[tuple[int, float, float, float, float]]:
    """Runs/s of N = 100 against each larger N, timed next to each other: three
    batches of 100 before and three after every larger batch, so both see the same
    machine state (a batch of 100 takes half a second here, and this box's speed
    drifts within seconds). Rows (N, median runs/s at N, median, slowest and
    fastest runs/s at 100 around it): the spread of the batches of 100 says how
    much the machine's speed moved while the larger batch ran (minutes at
    N = 100,000), which no pairing can take out."""

    def rate(n: int) -> float:
        t0 = time.perf_counter()
        ftsc.monte_carlo(BASE, n, vary=VARY, progress=False)
        return n / (time.perf_counter() - t0)

    rows = []
    for n in sizes:
        big, small = [], []
        for _ in range(rounds if n <= 1_000 else 1):
            small += [rate(100) for _ in range(3)]
            big.append(rate(n))
            small += [rate(100) for _ in range(3)]
        rows.append((n, statistics.median(big), statistics.median(small), min(small), max(small)))
    return rows


def best_of(f, rounds: int) -> float:
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def scaling(quick: bool, full: bool) -> dict[str, list[tuple]]:
    """ftsc's cost against duration, record_every, N and threads (min of rounds)."""
    r = 2 if quick else 3
    rows: dict[str, list[tuple]] = {"duration": [], "record_every": [], "n": [], "threads": []}
    for dur in (1.0, 10.0, 100.0):
        sc = BASE.replace({"simulation.duration": dur})
        text = sc.to_json()
        rows["duration"].append(
            (dur, best_of(lambda: _core.simulate(text, False), r), best_of(lambda: _core.simulate(text), r))  # noqa: B023
        )
    for every in (1, 10, 100):
        sc = BASE.replace({"simulation.record_every": every})
        text = sc.to_json()
        rows["record_every"].append((every, best_of(lambda: _core.simulate(text), r)))  # noqa: B023
    sizes = (100, 1_000, 10_000, 100_000) if full else (100, 1_000) if quick else (100, 1_000, 10_000)
    rows["n"] = flatness(tuple(n for n in sizes if n > 100), r)
    for threads in (1, 2):
        t = best_of(lambda: ftsc.monte_carlo(BASE, 1000, vary=VARY, threads=threads, progress=False), r)  # noqa: B023
        rows["threads"].append((threads, t, 1000 / t))
    return rows


def print_batches(n: int, pairs: dict[int, tuple[float, float, float]], columns: str) -> None:
    """A Markdown table of batch pairs: per thread count, each side's median time
    (and runs/s) and the paired ratio; `columns` names the last three columns."""
    print(f"\n| {n} metrics-only runs, mass ±20 % | {columns} |\n|---|---|---|---|")
    for threads, (a, b, ratio) in pairs.items():
        print(
            f"| {threads} thread{'s' if threads > 1 else ''} | {a:.2f} s ({n / a:.0f} runs/s) "
            f"| {b:.2f} s ({n / b:.0f} runs/s) | **{ratio:.2f}×** |"
        )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer rounds, N up to 1,000")
    ap.add_argument("--full", action="store_true", help="the scaling table up to N = 100,000")
    ap.add_argument("--batch-n", type=int, default=400, help="runs per batch of the batch pairs")
    ap.add_argument("--json", type=Path, help="also write the numbers here")
    ap.add_argument("--skip-scaling", action="store_true")
    ap.add_argument("--skip-pairs", action="store_true", help="only the scaling table")
    ap.add_argument("--peak-memory", action="store_true", help="measure the peak memory of 100,000 runs too")
    args = ap.parse_args(argv)
    # numba's worker threads start unpinned (warmup runs its prange kernel);
    # ftsc's kept thread starts in one_core, pinned with this thread
    nm.warmup()
    with one_core() as core:
        _core.simulate(BASE.to_json(), False)
        worst = check_agreement()
        single = None if args.skip_pairs else single_pairs(9 if args.quick else 25)
    print(f"CPU: {cpu()}; {os.cpu_count()} cores; numba {numba.__version__}; ftsc {ftsc.__version__}")
    print(f"kernels agree with ftsc to {worst:.1e} (relative, metrics and recorded rows)\n")

    result: dict = {"cpu": cpu(), "agreement": worst}
    if single is not None:
        where = f"both sides on CPU {core}" if core is not None else "not pinned"
        print(f"| one 10 s `case2-do` run ({where}) | ftsc | numba | ftsc / numba (paired median) |")
        print("|---|---|---|---|")
        for name, (a, b, ratio) in single.items():
            print(f"| {name} | {a * 1e3:.2f} ms | {b * 1e3:.2f} ms | **{1 / ratio:.2f}×** the time |")

        n = args.batch_n
        batch = batch_pairs(n, 3 if args.quick else 7)
        print_batches(n, batch, "ftsc | numba `prange` | ftsc / numba runs/s (paired median)")
        threads = thread_pair(n, 3 if args.quick else 7)
        print(
            f"\n2 threads / 1 thread: ftsc {1 / threads[2]:.2f}× (alternated: {threads[0]:.2f} s against "
            f"{threads[1]:.2f} s), numba {batch[1][1] / batch[2][1]:.2f}× (the batch pairs' medians)"
        )
        rigid = rigid_pairs(n, 3 if args.quick else 5)
        print_batches(n, rigid, "paper plant | rigid body + lag + wind | rigid / paper time")
        print(f"\n2 threads / 1 thread, rigid body + wind: {rigid[1][1] / rigid[2][1]:.2f}×")
        result.update(single=single, batch=batch, threads=threads, rigid=rigid)

    if not args.skip_scaling:
        rows = scaling(args.quick, args.full)
        result["scaling"] = rows
        print("\n| duration | metrics only | recording |\n|---|---|---|")
        for dur, a, b in rows["duration"]:
            print(f"| {dur:g} s | {a * 1e3:.1f} ms | {b * 1e3:.1f} ms |")
        print("\n| record_every (10 s run) | recording |\n|---|---|")
        for every, a in rows["record_every"]:
            print(f"| {every} | {a * 1e3:.1f} ms |")
        print(
            "\n| N (metrics only, all cores) | runs/s | N = 100 next to it (slowest–fastest) | N = 100 / N |"
            "\n|---|---|---|---|"
        )
        for n_, rate, small, lo, hi in rows["n"]:
            print(f"| {n_:,} | {rate:.0f} | {small:.0f} ({lo:.0f}–{hi:.0f}) | **{small / rate:.2f}** |")
        print("\n| threads (1,000 runs) | time | runs/s |\n|---|---|---|")
        for th, t, rate in rows["threads"]:
            print(f"| {th} | {t:.2f} s | {rate:.0f} |")
    peak = peak_memory() if args.peak_memory else None
    klass = cpu_class()
    figures = targets.verdict(result, klass, peak)
    print()
    print(targets.markdown(figures, klass))
    if args.json:
        result.update(cpu_class=klass, peak_mb=peak, verdict=[dataclasses.asdict(r) for r in figures])
        args.json.write_text(json.dumps(result, indent=1, default=str))


if __name__ == "__main__":
    main()
