"""Shared fixtures: the paper's runs, simulated once per test session, and a
real Dask cluster on this machine. Ctrl-C reaches the suite as in a terminal."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator
from concurrent.futures import Executor

import matplotlib

matplotlib.use("Agg")

import pytest

import ftsc

# A shell script that starts pytest in the background (`pytest &`, nohup)
# starts it with SIGINT ignored, and every process it starts inherits that; the
# Ctrl-C tests would then fail for the shell's sake. Python's own handler, as in
# a run from a terminal (a background job gets no Ctrl-C from the terminal).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def paper_runs() -> dict[str, ftsc.SimResult]:
    return {name: ftsc.simulate(name) for name in ("case1", "case1-tsmc", "case2", "case2-do")}


@pytest.fixture
def dask_executor() -> Iterator[Callable[[int], Executor]]:
    """`start(n_workers)`: the executor of a real Dask `LocalCluster` of that
    many single-threaded worker processes on 127.0.0.1, closed after the test."""
    distributed = pytest.importorskip("distributed")
    with contextlib.ExitStack() as stack:

        def start(n_workers: int) -> Executor:
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=40,
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # 8787 may be taken
                )
            )
            return stack.enter_context(distributed.Client(cluster)).get_executor()

        yield start
