"""A controller written in Python over a Monte Carlo batch (docs/loop.md).

ftsc's batch (``ftsc.monte_carlo``) runs FTSC in Rust. The same sampled scenarios
— run ``i`` is ``MonteCarloResult.scenario_of(i)``, with its own seed, so its own
turbulence — are then flown by the Python SE(3) controller of
``examples/se3_controller.py`` (and, for the cost of the Python loop alone, by
``ftsc.Controller``), one run per task on a ``ProcessPoolExecutor`` with one
process per worker. Each run's metrics come from ``ftsc.Recorder``.

    python examples/se3_montecarlo.py --runs 32 --workers 2 --duration 10

It prints what each costs per run and the distributions of the position IAE.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import multiprocessing
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import se3_controller

import ftsc

#: What the batch varies: ±20 % mass and inertia of the simulated vehicle (the
#: controllers keep the nominal model), a mean wind of 0–4 m/s along x.
VARY = {
    "plant.m": ftsc.relative(0.2),
    "plant.Ix": ftsc.relative(0.2),
    "plant.Iy": ftsc.relative(0.2),
    "wind.mean.0": "uniform(0, 4)",
}


def base_scenario(duration: float) -> ftsc.Scenario:
    """The example's helix at 100 Hz in moderate Dryden turbulence."""
    return se3_controller.scenario(wind=True, duration=duration)


def fly(task: tuple[str, str]) -> dict[str, object]:
    """One run in a worker process: ``(controller, scenario JSON)`` → its IAE and
    final error over x, y, z, and how long the loop took (s). A top-level function
    of plain data, so the pool can ship it."""
    which, text = task
    sc = ftsc.Scenario(json.loads(text))
    t0 = time.perf_counter()
    res = se3_controller.fly_se3(sc) if which == "se3" else se3_controller.fly_ftsc(sc)
    took = time.perf_counter() - t0
    return {
        "IAE": res.metrics["IAE"][:3],
        "final_error": res.metrics["final_error"][:3],
        "success": res.success,
        "seconds": took,
    }


def run_python(which: str, scenarios: list[ftsc.Scenario], workers: int) -> tuple[list[dict], float]:
    """Every scenario flown by `which` (``"se3"`` or ``"ftsc"``) on a process pool;
    the results in run order and the wall time (s)."""
    tasks = [(which, sc.to_json()) for sc in scenarios]
    context = multiprocessing.get_context("spawn")  # no fork of a process with Rust threads
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        out = list(pool.map(fly, tasks))
    return out, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> dict[str, object]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=32)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--duration", type=float, default=10.0, help="seconds of flight per run")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args(argv)
    sc = base_scenario(args.duration)

    t0 = time.perf_counter()
    mc = ftsc.monte_carlo(sc, args.runs, seed=args.seed, vary=VARY, threads=args.workers, progress=False)
    rust = time.perf_counter() - t0
    scenarios = [mc.scenario_of(i) for i in range(args.runs)]

    se3, se3_wall = run_python("se3", scenarios, args.workers)
    loop, loop_wall = run_python("ftsc", scenarios, args.workers)

    n, w = args.runs, args.workers
    print(f"{n} runs of {args.duration:g} s at 100 Hz (dt = 1 ms), {w} workers:")
    print(
        f"  Rust batch, FTSC (ftsc.monte_carlo):          {rust:7.2f} s wall, {rust * w / n * 1e3:8.1f} ms per run·worker"
    )
    print(
        f"  Python loop, ftsc.Controller + Recorder:      {loop_wall:7.2f} s wall, {loop_wall * w / n * 1e3:8.1f} ms per run·worker"
        f" ({np.median([r['seconds'] for r in loop]) * 1e3:.1f} ms median loop)"
    )
    print(
        f"  Python loop, SE(3) in numpy + Recorder:       {se3_wall:7.2f} s wall, {se3_wall * w / n * 1e3:8.1f} ms per run·worker"
        f" ({np.median([r['seconds'] for r in se3]) * 1e3:.1f} ms median loop)"
    )
    iae_rust = mc.metric("IAE")[:, :3].sum(axis=1)
    iae_loop = np.array([r["IAE"].sum() for r in loop])
    iae_se3 = np.array([r["IAE"].sum() for r in se3])
    lost = {
        "FTSC, Rust batch": np.linalg.norm(mc.metric("final_error")[:, :3], axis=1),
        "FTSC, Python loop": np.array([np.linalg.norm(r["final_error"]) for r in loop]),
        "SE(3), Python loop": np.array([np.linalg.norm(r["final_error"]) for r in se3]),
    }
    for name, v in [("FTSC, Rust batch", iae_rust), ("FTSC, Python loop", iae_loop), ("SE(3), Python loop", iae_se3)]:
        q = np.percentile(v, [5, 50, 95])
        print(
            f"  IAE x+y+z {name:20s}: 5 % {q[0]:.3f}, median {q[1]:.3f}, 95 % {q[2]:.3f} m·s; "
            f"{int(np.sum(lost[name] > 0.5))} of {n} runs end more than 0.5 m off"
        )
    return {"mc": mc, "se3": se3, "ftsc": loop, "seconds": {"rust": rust, "ftsc": loop_wall, "se3": se3_wall}}


if __name__ == "__main__":
    main(sys.argv[1:])
