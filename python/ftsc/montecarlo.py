"""``ftsc.monte_carlo``: randomized copies of a scenario, run in chunks on an
executor — local threads, a ``ProcessPoolExecutor``, or a Dask cluster's
``client.get_executor()`` — by the Rust core (rayon, GIL released).

:func:`monte_carlo` is a sequence of named steps: resolve the inputs
(:func:`_resolve_inputs`), plan the kept trajectories and check their memory
(:func:`_plan_trajectories`), plan the chunks (:func:`_plan_chunks`), run them on
an executor (:func:`_run_chunks`, the one loop, which a local batch runs on its
own thread pool) and assemble the table (:func:`_assemble`).

Run ``i`` draws its values from a counter-based generator keyed by ``(seed, i)``
(docs/semantics.md §22), so a batch is bit-identical whatever the thread count,
the chunking or the executor, and run ``i`` equals
``ftsc.simulate(result.scenario_of(i))``.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import math
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, schema
from .distributions import vary_spec
from .errors import ConfigError
from .montecarlo_result import METRIC_COLUMNS, MonteCarloResult
from .scenario import Scenario, ScenarioLike, as_scenario

__all__ = ["monte_carlo", "run_chunk"]


def run_chunk(
    scenario_json: str,
    vary_json: str,
    seed: int,
    start: int,
    stop: int,
    threads: int = 1,
    trajectory_every: int = 0,
) -> dict[str, Any]:
    """Runs ``start..stop`` of a batch: the unit of work handed to an executor.

    A top-level function of plain data, so any executor can ship it (Dask and
    ``ProcessPoolExecutor`` pickle it by name).

    Parameters
    ----------
    scenario_json, vary_json : str
        The scenario and the list of variations, as the core's JSON.
    seed : int
        The batch seed.
    start, stop : int
        The run range.
    threads : int
        Rust threads for this chunk (0: all cores).
    trajectory_every : int
        Keep every that many recorded samples (0: metrics only).

    Returns
    -------
    dict
        The core's arrays (``values``, ``status``, ``messages``, ``metrics``,
        ``trajectories``) and ``start``.
    """
    out = _core.monte_carlo_chunk(
        scenario_json, vary_json, int(seed), int(start), int(stop), int(threads), int(trajectory_every)
    )
    out["start"] = start
    return out


# --- the steps ----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Inputs:
    """What a batch runs: the scenario, the number of runs, the seed, the
    variations (checked, and as the core's JSON) and the threads per chunk."""

    scenario: Scenario
    n: int
    seed: int
    vary: list[dict[str, Any]]
    vary_json: str
    threads: int


def _resolve_inputs(
    scenario: ScenarioLike,
    n: int | None,
    seed: int | None,
    vary: Mapping[str, Any] | None,
    threads: int | None,
    local: bool,
) -> _Inputs:
    """The arguments, falling back on the scenario's ``[montecarlo]`` table, checked."""
    sc = as_scenario(scenario)
    table = sc.montecarlo
    n = int(table.get("n", 0) if n is None else n)
    seed = int(table.get("seed", 0) if seed is None else seed)
    if n < 0:
        raise ConfigError(f"n = {n}: the number of runs must be >= 0")
    if not 0 <= seed < 2**64:
        raise ConfigError(f"seed = {seed}: must be an integer in [0, 2^64)")
    spec = vary_spec(sc, table.get("vary", {}) if vary is None else vary)
    if threads is not None and threads < 0:
        raise ConfigError(f"threads = {threads}: must be >= 1 (or None for all cores)")
    # threads per chunk: locally all cores by default; on an executor one per task
    threads = (0 if local else 1) if threads is None else int(threads)
    return _Inputs(sc, n, seed, spec, json.dumps(spec), threads)


def _plan_trajectories(
    inputs: _Inputs,
    metrics_only: bool,
    record_every: int,
    signals: Sequence[str] | None,
    max_memory: int,
) -> tuple[list[str], int]:
    """The signals to keep and the decimation (none and 0 for a metrics-only batch),
    after checking that ``n`` runs of them fit in `max_memory` bytes."""
    if metrics_only:
        return [], 0
    names = [s for s, _ in schema.SIGNALS]
    keep = list(signals) if signals is not None else names
    for s in keep:
        if s not in names:
            raise ConfigError(f"signals: unknown signal {s!r} (choose from {', '.join(names)})")
    time = names[0]
    if time not in keep:
        keep.insert(0, time)
    if record_every < 1:
        raise ConfigError(f"record_every = {record_every}: must be >= 1")
    every = int(record_every)
    rows = (_core.record_rows(inputs.scenario.to_json()) - 1) // every + 1
    width = sum(w for s, w in schema.SIGNALS if s in keep)
    need = inputs.n * rows * width * 8
    if need > max_memory:
        raise ConfigError(
            f"trajectories of {inputs.n} runs × {rows} samples × {width} values need {need / 2**30:.2f} GiB "
            f"(max_memory = {max_memory / 2**30:.2f} GiB): raise record_every, keep fewer signals, "
            "or use metrics_only=True"
        )
    return keep, every


def _plan_chunks(n: int, chunk_size: int | None, local: bool, workers: int) -> list[tuple[int, int]]:
    """The run ranges ``(start, stop)`` of the chunks."""
    if chunk_size is None:
        # whole blocks of 8 runs (the vector path). Locally a chunk costs ~0.2 ms
        # against ~25 ms per block, and the workers finish up to a chunk apart, so
        # chunks are small: about 64 per worker, at most 32 blocks. An executor's
        # tasks cost more to ship: about 20 chunks in all, as many as 256 blocks.
        block = schema.BLOCK
        if local:
            chunk_size = block * max(1, min(32, math.ceil(n / (block * 64 * workers))))
        else:
            chunk_size = block * max(1, min(256, math.ceil(n / (block * 20))))
    if chunk_size < 1:
        raise ConfigError(f"chunk_size = {chunk_size}: must be >= 1")
    return [(s, min(s + chunk_size, n)) for s in range(0, n, chunk_size)]


def _progress(total: int, enabled: bool):
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover
        return None
    if not (enabled and sys.stderr.isatty()):
        return None
    return tqdm(total=total, unit="run", desc="monte carlo", smoothing=0.1)


def _run_chunks(executor: cf.Executor, tasks: list[tuple[Any, ...]], bar: Any) -> tuple[list[dict[str, Any]], bool]:
    """Submits one :func:`run_chunk` per task and collects the chunks as they
    finish. Ctrl-C cancels the chunks not started and returns what finished, with
    ``partial = True``."""
    done: list[dict[str, Any]] = []
    futures: list[cf.Future] = []
    try:
        for args in tasks:
            futures.append(executor.submit(run_chunk, *args))
        for fut in cf.as_completed(futures):
            out = fut.result()
            done.append(out)
            if bar is not None:
                bar.update(len(out["status"]))
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        return done, True
    return done, False


@contextlib.contextmanager
def _local_executor(workers: int) -> Iterator[cf.Executor]:
    """`workers` threads, each running whole chunks on one Rust thread, so no
    chunk ends in a barrier that idles the other cores."""
    pool = cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="ftsc-batch")
    try:
        yield pool
    finally:
        # after Ctrl-C the chunks not started are dropped; running ones finish in
        # the background and are not waited for
        pool.shutdown(wait=False, cancel_futures=True)


def _assemble(chunks: list[dict[str, Any]], inputs: _Inputs, partial: bool, keep: list[str]) -> MonteCarloResult:
    """The chunks, in run order, as one :class:`MonteCarloResult`."""
    chunks = sorted(chunks, key=lambda c: c["start"])
    vary = inputs.vary
    n_metrics = len(schema.METRICS)
    runs = [np.arange(c["start"], c["start"] + len(c["status"]), dtype=np.int64) for c in chunks]
    run = np.concatenate(runs) if runs else np.zeros(0, dtype=np.int64)
    values = np.concatenate([c["values"] for c in chunks]) if chunks else np.zeros((0, len(vary)))
    codes = np.concatenate([c["status"] for c in chunks]) if chunks else np.zeros(0, dtype=np.uint8)
    metrics = (
        np.concatenate([c["metrics"] for c in chunks]) if chunks else np.zeros((0, n_metrics, len(schema.CHANNELS)))
    )
    table: dict[str, np.ndarray] = {"run": run}
    for j, v in enumerate(vary):
        table[v["path"]] = values[:, j]
    # the core reports a status by its code, the index into schema.STATUS
    table["status"] = np.array(schema.STATUS, dtype=str)[codes] if len(codes) else np.zeros(0, dtype=str)
    table["message"] = np.array([m for c in chunks for m in c["messages"]], dtype=str)
    flat = metrics.reshape(len(run), len(METRIC_COLUMNS))
    for k, col in enumerate(METRIC_COLUMNS):
        table[col] = flat[:, k].copy()
    trajectories = None
    if keep:
        shape = (0, 0, len(schema.COLUMNS))
        data = np.concatenate([c["trajectories"] for c in chunks]) if chunks else np.zeros(shape)
        trajectories, col = {}, 0
        for name, width in schema.SIGNALS:
            if name in keep:
                trajectories[name] = data[:, :, col] if width == 1 else data[:, :, col : col + width]
            col += width
        time = schema.SIGNALS[0][0]
        if len(trajectories[time]):
            # one time axis: a finished run's (a failed run's samples are NaN)
            ok = table["status"] == schema.OK
            trajectories[time] = trajectories[time][np.argmax(ok)] if ok.any() else trajectories[time][0]
    return MonteCarloResult(table, inputs.scenario, vary, inputs.seed, inputs.n, partial, trajectories)


# --- the batch -------------------------------------------------------------------------------
def monte_carlo(
    scenario: ScenarioLike,
    n: int | None = None,
    seed: int | None = None,
    vary: Mapping[str, Any] | None = None,
    threads: int | None = None,
    executor: cf.Executor | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
    metrics_only: bool = True,
    record_every: int = 1,
    signals: Sequence[str] | None = None,
    max_memory: int = 2 << 30,
) -> MonteCarloResult:
    """Runs `n` randomized copies of `scenario`.

    Parameters
    ----------
    scenario : str, path, Scenario or dict
        Anything :func:`ftsc.simulate` takes; its ``[montecarlo]`` table gives the
        defaults of `n`, `seed` and `vary`.
    n : int, optional
        Number of runs.
    seed : int, optional
        Batch seed, in ``[0, 2^64)`` (default: the table's, else 0).
    vary : mapping, optional
        Field path → distribution: ``{"plant.m": ftsc.relative(0.2),
        "controller.position.alpha": "uniform(1, 2)"}`` (:mod:`ftsc.distributions`).
        Varying a ``plant.*`` field changes the simulated vehicle only, the
        controller keeps ``[vehicle]`` (model mismatch); varying ``vehicle.*``
        changes both.
    threads : int, optional
        Locally, the number of worker threads (default: all cores); with an
        `executor`, the Rust threads of each task (default 1).
    executor : concurrent.futures.Executor, optional
        Where the chunks run (a Dask ``client.get_executor()``, a
        ``ProcessPoolExecutor``); chunks of plain data go to :func:`run_chunk`.
        Results are identical in every case.
    chunk_size : int, optional
        Runs per chunk (progress and Ctrl-C act between chunks).
    progress : bool
        Show a progress bar (with tqdm, on a terminal).
    metrics_only : bool
        False keeps every `record_every`-th recorded sample of the chosen
        `signals` (default: all) per run, in ``trajectories``.
    record_every : int
        Decimation of the kept trajectories.
    signals : sequence of str, optional
        Names of :data:`ftsc.SIGNALS` to keep.
    max_memory : int
        Bytes the kept trajectories may take; checked before anything runs.

    Returns
    -------
    MonteCarloResult
        One row per finished run. Ctrl-C stops at the next chunk and returns the
        finished runs with ``partial = True``.

    Raises
    ------
    ConfigError
        For bad arguments, an unknown or non-numeric varied field, a distribution
        that does not parse or whose parameters are invalid, or trajectories that
        would not fit in `max_memory`.
    """
    local = executor is None
    inputs = _resolve_inputs(scenario, n, seed, vary, threads, local)
    keep, every = _plan_trajectories(inputs, metrics_only, record_every, signals, max_memory)
    workers = inputs.threads or os.cpu_count() or 1
    chunks = _plan_chunks(inputs.n, chunk_size, local, workers)
    # locally every worker thread runs its chunks on one Rust thread
    per_chunk = 1 if local else inputs.threads
    base = inputs.scenario.to_json()
    tasks = [(base, inputs.vary_json, inputs.seed, a, b, per_chunk, every) for a, b in chunks]
    bar = _progress(inputs.n, progress)
    try:
        with _local_executor(workers) if local else contextlib.nullcontext(executor) as ex:
            done, partial = _run_chunks(ex, tasks, bar)
    finally:
        if bar is not None:
            bar.close()
    return _assemble(done, inputs, partial, keep)
