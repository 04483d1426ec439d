"""What the core's hardening gives the Python user (issue #16): Ctrl-C stops a
long run and a long batch chunk within a fraction of a second, even as the first
call of a process; a valid-looking waypoint list that the solver cannot handle
is a named ConfigError; a step that does not resolve a fast mode is flagged
(result.warning, NumericalWarning, batch status "unsound") or rejected."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import ftsc

# A child process that starts a long run (or chunk), is sent SIGINT after
# `delay` seconds, and reports how long the interrupt took to land.
CHILD = textwrap.dedent(
    """
    import sys, time, threading, os, signal
    import ftsc
    from ftsc import _core
    what, delay = sys.argv[1], float(sys.argv[2])
    sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 2000.0, "simulation.record_every": 1000})
    threading.Timer(delay, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.perf_counter()
    try:
        if what == "run":
            _core.simulate(sc.to_json(), False)
        else:
            import json
            vary = json.dumps([{"path": "plant.m", "dist": {"dist": "relative", "fraction": 0.2}}])
            _core.monte_carlo_chunk(sc.to_json(), vary, 0, 0, 64, 2, 0)
        print("FINISHED")
    except KeyboardInterrupt:
        print("INTERRUPTED", time.perf_counter() - t0 - delay)
    """
)


@pytest.mark.parametrize("what", ["run", "chunk"])
def test_ctrl_c_stops_a_long_first_call_at_once(what):
    # 2000 s of case2-do take minutes; the interrupt must land within a second
    done = subprocess.run([sys.executable, "-c", CHILD, what, "0.5"], capture_output=True, text=True, timeout=120)
    assert "PanicException" not in done.stderr and "Failed to access NumPy" not in done.stderr, done.stderr
    words = done.stdout.split()
    assert words[:1] == ["INTERRUPTED"], (done.stdout, done.stderr)
    assert float(words[1]) < 1.0, done.stdout


def test_ctrl_c_stops_a_batch_s_worker_threads_too():
    # the local executor's chunks run on worker threads, which do not see the
    # signal; the front stops them in the core, so the process ends at once
    # (before, they ran to the end and the interpreter waited for them at exit)
    code = textwrap.dedent(
        """
        import os, signal, sys, threading, time
        import ftsc
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.perf_counter()
        sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 400.0})
        mc = ftsc.monte_carlo(sc, 16, vary={"plant.m": ftsc.relative(0.2)}, progress=False, chunk_size=8)
        print("RETURNED", mc.partial, len(mc), round(time.perf_counter() - t0, 2), flush=True)
        """
    )
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    took = time.perf_counter() - t0
    words = done.stdout.split()
    assert words[:3] == ["RETURNED", "True", "0"], (done.stdout, done.stderr)
    # each chunk is 8 runs of 400 s, minutes of work: the process must end within
    # seconds of the interrupt, import and start-up included
    assert took < 30, (took, done.stdout)


def test_the_interrupt_of_a_sigint_handler_is_what_propagates():
    # a user's own handler raising another exception: that exception arrives
    code = textwrap.dedent(
        """
        import os, signal, threading
        import ftsc
        class Stop(Exception): pass
        def handler(*_): raise Stop()
        signal.signal(signal.SIGINT, handler)
        threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            ftsc.simulate("case2-do", simulation__duration=2000.0, simulation__record_every=1000)
        except Stop:
            print("STOP")
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "STOP", (done.stdout, done.stderr)


def test_waypoint_times_the_solver_cannot_handle_are_named():
    ref = {"kind": "waypoints", "points": [[0, 0, 0, 0], [1, 0, 0, 0], [2, 0, 0, 0]], "times": [0, 1, 1e20]}
    with pytest.raises(ftsc.ConfigError, match=r"reference\.times\.2 = .*must be within"):
        ftsc.simulate("case1", {"reference": ref})
    ref["times"] = [0, 1e-7, 1]
    with pytest.raises(ftsc.ConfigError, match="at most 1e6 times the shortest"):
        ftsc.simulate("case1", {"reference": ref})


def test_a_step_that_does_not_resolve_the_filter_is_flagged_then_rejected():
    # Case I at dt = 0.05 (ω·dt = 2.5 on the command filter) used to end 25 m away
    # from its 2 m set-point and report success
    with pytest.warns(
        ftsc.NumericalWarning, match=r"simulation\.dt = 0\.05 s does not resolve the attitude command filter"
    ):
        r = ftsc.simulate("case1", simulation__dt=0.05)
    assert r.success and "controller.filter.omega sets 50" in r.warning
    assert np.abs(r.position[-1] - 2.0).max() > 1.0  # it really is wrong
    assert ftsc.simulate("case1", simulation__dt=0.01).warning is None
    with pytest.raises(
        ftsc.ConfigError, match=r"simulation\.dt = 0\.06: RK4 is unstable on the attitude command filter"
    ):
        ftsc.simulate("case1", simulation__dt=0.06)
    mc = ftsc.monte_carlo("case1", 8, vary={"simulation.dt": ftsc.choice([0.001, 0.03])}, progress=False)
    coarse = mc["simulation.dt"] == 0.03
    assert coarse.any() and (~coarse).any()
    assert set(mc["status"][coarse]) == {"unsound"} and set(mc["status"][~coarse]) == {"ok"}
    assert all("does not resolve" in m for m in mc["message"][coarse])


def test_a_divergence_says_when_the_step_was_too_coarse():
    with pytest.raises(
        ftsc.DivergenceError, match=r"diverged at t = .*; note: simulation\.dt = 0\.054 s does not resolve"
    ):
        ftsc.simulate("case1", simulation__dt=0.054, simulation__duration=60.0)


def test_sigint_default_handler_is_restored():
    # the binding does not install a handler of its own
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    t0 = time.perf_counter()
    ftsc.simulate("case1", simulation__duration=0.1)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert time.perf_counter() - t0 < 60
