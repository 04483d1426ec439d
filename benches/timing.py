"""How the bench scripts time one thing against another: in one process, in
turns, on one core where that is what is compared. Needs neither numba nor ftsc.

- `rotated`: each callable once a round, the order rotated one place a round,
  so that every one of them sees the machine's state as the others do;
- `paired`: two callables that way, with the median of their per-round ratio;
- `one_core`: this thread, and the threads started from it meanwhile, on one CPU.
"""

from __future__ import annotations

import contextlib
import os
import statistics
import time
from collections.abc import Callable, Iterator


def rotated(calls: dict[str, Callable[[], object]], rounds: int) -> dict[str, list[float]]:
    """Seconds of each call in each round; round k starts with the k-th call
    (modulo their number) and goes on in the dict's order."""
    names = list(calls)
    times: dict[str, list[float]] = {name: [] for name in names}
    for k in range(rounds):
        shift = k % len(names)
        for name in names[shift:] + names[:shift]:
            t0 = time.perf_counter()
            calls[name]()
            times[name].append(time.perf_counter() - t0)
    return times


def paired(a: Callable[[], object], b: Callable[[], object], rounds: int) -> tuple[float, float, float]:
    """Median seconds of `a` and of `b`, and the median of b/a per round (a first in
    even rounds, b first in odd ones)."""
    times = rotated({"a": a, "b": b}, rounds)
    ta, tb = times["a"], times["b"]
    ratio = [y / x for x, y in zip(ta, tb, strict=True)]
    return statistics.median(ta), statistics.median(tb), statistics.median(ratio)


@contextlib.contextmanager
def one_core() -> Iterator[int | None]:
    """This thread pinned to one CPU, so that both sides of a single-run pair run
    on the same core. ftsc runs a single run on a thread it keeps between calls,
    started at the first call with its creator's CPUs; on two vCPUs whose speeds
    differ for seconds at a time (the Zen 3 box of BENCHMARKS.md), that thread
    and this one ran on different vCPUs for whole series of rounds, and pairs
    read up to 0.92x where, pinned, the same build gave 0.56-0.58x. Threads
    started meanwhile keep the pin (ftsc's kept threads take on their caller's
    CPUs at each call). Yields the CPU, or None where the OS cannot pin (then
    nothing changes)."""
    if not hasattr(os, "sched_setaffinity"):
        yield None
        return
    before = os.sched_getaffinity(0)
    cpu = min(before)
    os.sched_setaffinity(0, {cpu})
    try:
        yield cpu
    finally:
        os.sched_setaffinity(0, before)
