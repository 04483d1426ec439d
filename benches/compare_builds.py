"""Two builds of the extension, `_core.simulate` of each alternated in one process.

    python benches/compare_builds.py OLD.so NEW.so [--rounds R] [--reps K] [--durations 0.01,1,10]

`OLD.so` and `NEW.so` are copies of `ftsc/_core.abi3.so` (or cargo's
`target/release/lib_core.so`) built from two versions of the code. Both are
loaded side by side, so both are timed in the same machine state: for each
duration of a metrics-only `case2-do` run, `R` rounds of `K` calls of each build,
the order swapped every round, all on one CPU; it prints the median time a
call of each and the median of NEW/OLD per round. Before timing, it checks that
both builds give the same bits (every metric, and a recorded run's data): a
change that is only about speed must keep them.

    python benches/compare_builds.py OLD.so NEW.so --numba [--rounds R]

adds issue #17's single-run figure for each build: a 10 s metrics-only run of
each build and of the metrics-only numba kernel (`numba_metrics.run_metrics`)
in every round, the order rotated each round, and the median per round of each
build's time over numba's.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
from pathlib import Path

import numpy as np

import ftsc

# the bench scripts' folder, for timing.py and the numba kernels
sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import one_core, paired, rotated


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
    ta, tb, ratio = paired(lambda: _calls(a, text, reps), lambda: _calls(b, text, reps), rounds)
    return ta / reps, tb / reps, ratio


def _calls(module, text: str, reps: int) -> None:
    for _ in range(reps):
        module.simulate(text, False)


def against_numba(builds: dict, text: str, rounds: int) -> dict[str, tuple[float, float]]:
    """Each build's median seconds for one run and median time over the numba
    kernel's in the same round, the three (or more) rotated every round."""
    import numba_metrics as nm

    nm.warmup()
    p = nm.params()
    calls = {"numba": lambda: nm.run_metrics(p)} | {
        label: (lambda m=m: m.simulate(text, False)) for label, m in builds.items()
    }
    times = rotated(calls, rounds)
    out = {"numba": (statistics.median(times["numba"]), 1.0)}
    for label in builds:
        ratios = [t / n for t, n in zip(times[label], times["numba"], strict=True)]
        out[label] = (statistics.median(times[label]), statistics.median(ratios))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--reps", type=int, default=0, help="calls a round (default: about 50 ms of calls)")
    ap.add_argument("--durations", default="0.01,1,10", help="run durations in seconds, comma-separated")
    ap.add_argument("--numba", action="store_true", help="each build's 10 s run against the numba kernel instead")
    args = ap.parse_args(argv)
    for path in (args.old, args.new):
        if not path.is_file():
            print(f"{path}: no such file", file=sys.stderr)
            return 2
    with one_core():  # each build's kept thread starts inside, pinned too
        return compare(args)


def compare(args: argparse.Namespace) -> int:
    old, new = load(args.old), load(args.new)
    base = ftsc.Scenario.builtin("case2-do")
    if args.numba:
        text = base.to_json()
        if not same_bits(old, new, text):
            print("the two builds give different results", file=sys.stderr)
            return 1
        rows = against_numba({"old": old, "new": new}, text, args.rounds)
        print("| 10 s metrics-only run | median | time / numba's (paired median) |\n|---|---|---|")
        for label, (t, ratio) in rows.items():
            print(f"| {label} | {t * 1e3:.2f} ms | **{ratio:.3f}×** |")
        return 0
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
