"""Two builds of the extension, `_core.simulate` of each alternated in one process.

    python benches/compare_builds.py OLD.so NEW.so [--rounds R] [--reps K] [--durations 0.01,1,10]

`OLD.so` and `NEW.so` are copies of `ftsc/_core.abi3.so` (or cargo's
`target/release/lib_core.so`) built from two versions of the code. Both are
loaded side by side, so both are timed in the same machine state: for each
duration of a metrics-only `case2-do` run, `R` rounds of `K` calls of each build,
the order swapped every round; it prints the median time a call of each and
the median of NEW/OLD per round. Before timing, it checks that both builds give
the same bits (every metric, and a recorded run's data): a change that is only
about speed must keep them.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import ftsc


def load(path: Path):
    """The extension module in `path`, loaded beside any other copy of it."""
    spec = importlib.util.spec_from_file_location("ftsc._core", path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"{path}: not a loadable extension module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def same_bits(a, b, text: str) -> bool:
    ma, mb = a.simulate(text, False)["metrics"], b.simulate(text, False)["metrics"]
    ra, rb = a.simulate(text)["data"], b.simulate(text)["data"]
    return (
        ma.keys() == mb.keys()
        and all(np.array_equal(ma[k], mb[k], equal_nan=True) for k in ma)
        and (np.array_equal(ra, rb, equal_nan=True))
    )


def alternate(a, b, text: str, rounds: int, reps: int) -> tuple[float, float, float]:
    """Median seconds a call of `a`, of `b`, and the median of b/a per round."""
    ta, tb, ratio = [], [], []
    for k in range(rounds):
        order = [(a, ta), (b, tb)] if k % 2 == 0 else [(b, tb), (a, ta)]
        for module, out in order:
            t0 = time.perf_counter()
            for _ in range(reps):
                module.simulate(text, False)
            out.append((time.perf_counter() - t0) / reps)
        ratio.append(tb[-1] / ta[-1])
    return statistics.median(ta), statistics.median(tb), statistics.median(ratio)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--reps", type=int, default=0, help="calls a round (default: about 50 ms of calls)")
    ap.add_argument("--durations", default="0.01,1,10", help="run durations in seconds, comma-separated")
    args = ap.parse_args(argv)
    for path in (args.old, args.new):
        if not path.is_file():
            print(f"{path}: no such file", file=sys.stderr)
            return 2
    old, new = load(args.old), load(args.new)
    base = ftsc.Scenario.builtin("case2-do")
    print("| run | old | new | new / old (paired median) |\n|---|---|---|---|")
    for dur in (float(d) for d in args.durations.split(",")):
        text = base.replace({"simulation.duration": dur}).to_json()
        if not same_bits(old, new, text):
            print(f"the two builds give different results for a {dur:g} s run", file=sys.stderr)
            return 1
        reps = args.reps or max(1, round(0.05 / max(dur * 1e-3, 1e-4)))
        t_old, t_new, ratio = alternate(old, new, text, args.rounds, reps)
        print(f"| {dur:g} s | {t_old * 1e6:,.0f} µs | {t_new * 1e6:,.0f} µs | **{ratio:.3f}×** |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
