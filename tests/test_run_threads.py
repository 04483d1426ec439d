"""The threads single runs and batch chunks go to: kept between calls (a new
thread per call cost about 90 µs, most of a short run), one per call where none
is idle, so that concurrent calls never wait for each other, and none inherited
by a forked process, which starts its own."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import ftsc

pytestmark = pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="counts threads by /proc")

SHORT = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.5})


def _run_threads() -> int:
    """Threads of this process named as the kept ones."""
    names = (p.read_text().strip() for p in Path("/proc/self/task").glob("*/comm"))
    return sum(name == "ftsc-run" for name in names)


def test_sequential_runs_reuse_one_thread():
    ftsc.simulate(SHORT)
    before = _run_threads()
    assert before >= 1
    for _ in range(30):
        ftsc.simulate(SHORT)
    # one call at a time needs one thread: no new ones, none leaked
    assert _run_threads() == before


def test_concurrent_runs_get_a_thread_each_and_the_same_bits():
    masses = [1.6, 1.8, 2.0, 2.2, 2.4, 2.6]
    alone = [ftsc.simulate(SHORT, {"plant.m": m}) for m in masses]
    start = threading.Barrier(len(masses))

    def run(m):
        start.wait(timeout=30)
        return ftsc.simulate(SHORT, {"plant.m": m})

    with ThreadPoolExecutor(len(masses)) as pool:
        together = list(pool.map(run, masses, timeout=120))
    for a, b in zip(alone, together, strict=True):
        assert np.array_equal(a.position, b.position) and np.array_equal(a.rotor_speed, b.rotor_speed)
    # the extra threads end once as many as the cores are idle (each ends just
    # after handing back its result: give them a moment)
    deadline = time.monotonic() + 10
    while _run_threads() > (os.cpu_count() or 2) and time.monotonic() < deadline:
        time.sleep(0.01)
    assert 1 <= _run_threads() <= (os.cpu_count() or 2)


# a parent that runs, forks, and has the child run: the child has none of the
# parent's kept threads, so it must start one rather than hand its run to a
# thread that is not there (and wait forever)
FORK = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    import ftsc
    sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.5})
    parent = ftsc.simulate(sc).position
    pid = os.fork()
    if pid == 0:
        child = ftsc.simulate(sc).position
        os._exit(0 if np.array_equal(child, parent) else 3)
    _, status = os.waitpid(pid, 0)
    print("CHILD", os.waitstatus_to_exitcode(status))
    """
)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_runs():
    done = subprocess.run([sys.executable, "-c", FORK], capture_output=True, text=True, timeout=120)
    assert done.stdout.split() == ["CHILD", "0"], (done.stdout, done.stderr)


# Ctrl-C in a long run, then more runs on the same threads: the interrupted
# run's thread finished its work and takes the next
AFTER_CTRL_C = textwrap.dedent(
    """
    import os, signal, threading
    import numpy as np
    import ftsc
    long = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 2000.0, "simulation.record_every": 1000})
    short = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.5})
    first = ftsc.simulate(short).position
    threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        ftsc.simulate(long)
        print("FINISHED")
    except KeyboardInterrupt:
        print("INTERRUPTED")
    again = [ftsc.simulate(short).position for _ in range(3)]
    print("SAME" if all(np.array_equal(a, first) for a in again) else "DIFFERENT")
    """
)


def test_runs_after_an_interrupted_one():
    done = subprocess.run([sys.executable, "-c", AFTER_CTRL_C], capture_output=True, text=True, timeout=120)
    assert done.stdout.split() == ["INTERRUPTED", "SAME"], (done.stdout, done.stderr)


# a batch's chunks go to the kept threads too: a process that only runs
# batches, one chunk at a time, keeps one such thread, and the batches keep
# their bits
BATCHES = textwrap.dedent(
    """
    from pathlib import Path
    import numpy as np
    import ftsc
    def kept():
        return sum(p.read_text().strip() == "ftsc-run" for p in Path("/proc/self/task").glob("*/comm"))
    sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.2})
    batches = [ftsc.monte_carlo(sc, n=3, vary={"plant.m": "relative(0.2)"}, threads=1, progress=False) for _ in range(5)]
    iae = [np.asarray(b.table["IAE.x"]) for b in batches]
    same = all(np.array_equal(a, iae[0]) for a in iae) and len(iae[0]) == 3
    print("KEPT", kept(), "SAME" if same else "DIFFERENT")
    """
)


def test_batch_chunks_run_on_the_kept_threads():
    done = subprocess.run([sys.executable, "-c", BATCHES], capture_output=True, text=True, timeout=120)
    assert done.stdout.split() == ["KEPT", "1", "SAME"], (done.stdout, done.stderr)


# a call's work runs on its caller's CPUs, as on a thread the caller started:
# a kept thread takes them on for each call, a pin and its end alike
PINNED = textwrap.dedent(
    """
    import os
    from pathlib import Path
    import ftsc
    def kept():
        tids = [int(p.parent.name) for p in Path("/proc/self/task").glob("*/comm") if p.read_text().strip() == "ftsc-run"]
        return [sorted(os.sched_getaffinity(t)) for t in tids]
    sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.2})
    every = sorted(os.sched_getaffinity(0))
    ftsc.simulate(sc)
    print("UNPINNED", kept() == [every])
    os.sched_setaffinity(0, {every[-1]})
    ftsc.simulate(sc)
    print("PINNED", kept() == [[every[-1]]])
    os.sched_setaffinity(0, set(every))
    ftsc.monte_carlo(sc, n=2, threads=1, progress=False)
    print("BATCH", kept() == [every])
    """
)


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs")
def test_a_call_runs_on_its_callers_cpus():
    done = subprocess.run([sys.executable, "-c", PINNED], capture_output=True, text=True, timeout=120)
    assert done.stdout.split() == ["UNPINNED", "True", "PINNED", "True", "BATCH", "True"], (done.stdout, done.stderr)
