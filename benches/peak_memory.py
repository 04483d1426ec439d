"""Peak resident memory of a metrics-only Monte Carlo batch.

    python benches/peak_memory.py [N] [DURATION]

Memory of a metrics-only batch is O(runs) and independent of the run length, so
the default uses 1 s runs of `case2-do` (mass ±20 %) to keep the wall time short;
pass DURATION = 10 for the full runs.

The peak is this process's own: Linux's `VmHWM`, the high-water mark of the memory
of the program running now. `getrusage`'s `ru_maxrss` is not: Linux carries it
over from the process that forked this one, so launched from a large process
(`like_for_like.py --peak-memory`) it reported that process's size.
"""

from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import ftsc


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far, in MB."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes there, kB elsewhere


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    duration = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
    base = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": duration})
    before = peak_rss_mb()
    t0 = time.perf_counter()
    res = ftsc.monte_carlo(base, n, seed=0, vary={"plant.m": ftsc.relative(0.2)}, progress=False)
    elapsed = time.perf_counter() - t0
    peak = peak_rss_mb()
    print(
        f"{len(res)} runs of {duration:g} s in {elapsed:.1f} s ({len(res) / elapsed:.0f} runs/s); "
        f"peak RSS {peak:.0f} MB (after import: {before:.0f} MB); table {sum(v.nbytes for v in res.table.values()) / 2**20:.1f} MB"
    )


if __name__ == "__main__":
    main()
