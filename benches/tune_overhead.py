"""What a study costs beyond its runs: ``ftsc.tune``'s wall time against the raw
batch time of the same runs, and trials per second (BENCHMARKS.md, "Tuning").

    python benches/tune_overhead.py [--trials 48] [--n 16] [--batch 8] [--repeats 5]

For each repeat, interleaved: a CMA-ES study of Case II (``case2-do``, 10 s runs)
over ±20 % mass and a random disturbance phase, in memory and in a SQLite file;
then the raw batch: the same trials' parameter sets over the same samples in one
``ftsc.evaluate`` call (all the study's runs, no sampler, no storage). Optuna,
cmaes and scipy are imported before the clock starts (a one-time cost of about a
second, paid by a study's first trial otherwise). Each repeat prints its times; the summary gives the medians
of the per-repeat ratios (the shared machine's noise is larger than the
overhead, so only ratios within a repeat mean anything).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cmaes  # noqa: F401  (imported before the clock: see above)
import optuna  # noqa: F401

import ftsc

SPACE = {
    "controller.position.alpha": "0.5:5",
    "controller.position.tau": "0.05:1:log",
    "controller.position.kn": "0.1:10:log",
    "controller.position.p/r": "odd_pair(11)",
}
OBJECTIVE = "mean(IAE.x + IAE.y + IAE.z) + 0.002 * mean(effort.Ux + effort.Uy + effort.Uz)"
VARY = {"plant.m": "relative(0.2)", "disturbance.1.phase": "uniform(0, 6.283185307179586)"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=48)
    ap.add_argument("--n", type=int, default=16)
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    sc = ftsc.Scenario.builtin("case2-do")
    kw = dict(vary=VARY, n=args.n, trials=args.trials, batch=args.batch, seed=5, progress=False)
    rows = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = ftsc.tune(sc, SPACE, OBJECTIVE, **kw)
        memory = (time.perf_counter() - t0, res.batch_seconds)
        with tempfile.TemporaryDirectory() as tmp:
            url = f"sqlite:///{Path(tmp) / 'tune.db'}"
            t0 = time.perf_counter()
            stored = ftsc.tune(sc, SPACE, OBJECTIVE, storage=url, **kw)
            sqlite = (time.perf_counter() - t0, stored.batch_seconds)
        sets = [res._params(t) for t in res.study.trials]
        t0 = time.perf_counter()
        raw = ftsc.evaluate(sc, sets, vary=VARY, n=args.n, seed=5, progress=False)
        rows.append((time.perf_counter() - t0, memory, sqlite))
    runs = len(raw)
    print(
        f"{args.trials} trials × {args.n} samples = {runs} runs of 10 s (case2-do), batch {args.batch}, "
        f"{args.repeats} repeats (raw, in memory, SQLite interleaved)"
    )
    print(f"{'repeat':<8}{'raw (s)':>9}{'memory (s)':>12}{'its batches':>13}{'SQLite (s)':>12}{'its batches':>13}")
    for i, (r, (m, mb), (q, qb)) in enumerate(rows):
        print(f"{i:<8}{r:>9.2f}{m:>12.2f}{mb:>13.2f}{q:>12.2f}{qb:>13.2f}")

    def median(xs: list[float]) -> float:
        xs = sorted(xs)
        k = len(xs) // 2
        return xs[k] if len(xs) % 2 else (xs[k - 1] + xs[k]) / 2

    for name, i in (("in memory", 1), ("SQLite", 2)):
        wall = [row[i][0] for row in rows]
        inside = [row[i][1] for row in rows]
        raw_s = [row[0] for row in rows]
        print(
            f"{name}: study / raw batch {median([w / r - 1 for w, r in zip(wall, raw_s)]):+.1%}, "
            f"outside its batches (sampler, storage, objective) {median([(w - b) / b for w, b in zip(wall, inside)]):+.1%}, "
            f"its batches / raw {median([b / r - 1 for b, r in zip(inside, raw_s)]):+.1%}; "
            f"{args.trials / median(wall):.1f} trials/s, {runs / median(wall):.0f} runs/s (medians)"
        )
    print(f"raw batch: {runs / median([row[0] for row in rows]):.0f} runs/s (median)")


if __name__ == "__main__":
    main()
