"""``ftsc.monte_carlo``: randomized copies of a scenario, run in chunks on an
executor — local threads, a ``ProcessPoolExecutor``, or a Dask cluster's
``client.get_executor()`` — by the Rust core (rayon, GIL released).

:func:`monte_carlo` is a sequence of named steps: resolve the inputs
(:func:`_resolve_inputs`), plan what is kept and check that the table, the
trajectories and the chunks in flight fit in memory (:func:`_plan`), run the
chunks on an executor, a bounded number at a time (:func:`_run_chunks`, the one
loop, which a local batch runs on its own thread pool, and which keeps what
finished when Ctrl-C or a failing executor stops it), copying each into the
batch's arrays as it finishes (:class:`_Collector`), and assemble the table.

Run ``i`` draws its values from a counter-based generator keyed by ``(seed, i)``
(docs/semantics.md §22), so a batch is bit-identical whatever the thread count,
the chunking or the executor, and run ``i`` equals
``ftsc.simulate(result.scenario_of(i))``.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import logging
import math
import os
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, distributions, schema
from .distributions import vary_spec
from .errors import ConfigError, did_you_mean, one_line, quote
from .montecarlo_result import METRIC_COLUMNS, MonteCarloResult
from .scenario import N_LIMIT, SEED_LIMIT, Scenario, ScenarioLike, as_scenario, count

if TYPE_CHECKING:  # for the annotations only
    from numpy.typing import ArrayLike

__all__ = ["monte_carlo", "run_chunk"]

_log = logging.getLogger(__name__)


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
    seed = count("seed", seed, 0, SEED_LIMIT)
    start, stop = count("start", start, 0, N_LIMIT), count("stop", stop, 0, N_LIMIT)
    threads, every = count("threads", threads, 0), count("trajectory_every", trajectory_every, 0)
    out = _core.monte_carlo_chunk(scenario_json, vary_json, seed, start, stop, threads, every)
    out["start"] = start
    return out


#: The fields that set how many rows a run records (its steps, docs/semantics.md §23, and a
#: row every ``record_every``): a batch that keeps trajectories cannot vary them.
GRID_FIELDS = ("simulation.dt", "simulation.duration", "simulation.record_every")

#: The status of the runs of a chunk the executor failed to run (the core's status of an
#: internal error: the run has no metrics, the message says why).
FAILED = "failed"


# --- the steps ----------------------------------------------------------------------------
def _check_executor(executor: Any) -> None:
    """Refuses an `executor` that is not a ``concurrent.futures.Executor``, saying what to
    pass (a ``distributed.Client`` has a ``submit`` too, but its futures are not
    ``concurrent.futures`` ones)."""
    if executor is not None and not isinstance(executor, cf.Executor):
        raise ConfigError(
            f"executor = {quote(executor)}: must be a concurrent.futures.Executor, e.g. "
            "concurrent.futures.ProcessPoolExecutor() or distributed.Client(...).get_executor() "
            "(None: local threads)"
        )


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
    if n is None and "n" not in table:
        raise ConfigError(
            f"n: how many runs? give n (ftsc montecarlo --n N), or an n in the [montecarlo] table of {sc.name!r}"
        )
    n = count("n", table["n"] if n is None else n, 0, N_LIMIT, " (the number of runs)")
    seed = count("seed", table.get("seed", 0) if seed is None else seed, 0, SEED_LIMIT)
    spec = vary_spec(sc, table.get("vary", {}) if vary is None else vary)
    if threads is not None:
        threads = count("threads", threads, 0, None, " (0 or None: all cores)")
    # threads per chunk: locally all cores by default; on an executor one per task
    threads = (0 if local else 1) if threads is None else threads
    return _Inputs(sc, n, seed, spec, json.dumps(spec), threads)


@dataclass(frozen=True)
class _Plan:
    """How a batch runs and what it keeps: the signals (none for metrics only),
    the decimation of the recorded rows (0: metrics only), the rows kept per run,
    the chunk size, how many chunks may be in flight at once, and whether the
    runs past the last whole block go one per chunk (default chunking)."""

    keep: list[str]
    every: int
    rows: int
    chunk_size: int
    in_flight: int
    split_tail: bool


def _signals(metrics_only: bool, record_every: Any, signals: Sequence[str] | None) -> tuple[list[str], int]:
    """The signals to keep (time first) and the decimation; none and 0 for a
    metrics-only batch."""
    if metrics_only:
        return [], 0
    every = count("record_every", record_every, 1)
    names = [s for s, _ in schema.SIGNALS]
    if isinstance(signals, str) or (signals is not None and not isinstance(signals, Sequence)):
        raise ConfigError(f"signals = {quote(signals)}: must be a list of signal names ({', '.join(names)})")
    keep = list(signals) if signals is not None else names
    for s in keep:
        if s not in names:
            raise ConfigError(
                f"signals: unknown signal {quote(s)}{did_you_mean(s, names)} (choose from {', '.join(names)})"
            )
    time = names[0]
    if time not in keep:
        keep.insert(0, time)
    return keep, every


def _plan(
    inputs: _Inputs,
    metrics_only: bool,
    record_every: Any,
    signals: Sequence[str] | None,
    chunk_size: Any,
    local: bool,
    workers: int,
    max_memory: Any,
    metrics_only_is: str = "metrics_only=True",
) -> _Plan:
    """The batch's :class:`_Plan`, after checking that a batch keeping trajectories
    varies none of the :data:`GRID_FIELDS` and that it fits in `max_memory`
    bytes: the run table (every metric per channel, the sampled values, the
    statuses), the kept trajectories (filled in place as chunks finish, so they
    are held once) and the chunks in flight, each as the core returns it (with
    trajectories, every column of every kept row, and the core's copy while it
    hands them over). `metrics_only_is` is how the caller's messages say "keep no
    trajectories" (``signals=None`` for :func:`ftsc.evaluate`)."""
    keep, every = _signals(metrics_only, record_every, signals)
    limit = count("max_memory", max_memory, 0, None, " (bytes)")
    if keep:
        _check_grid(inputs.vary, metrics_only_is)
    n, in_flight = inputs.n, 2 * max(1, workers)
    rows = _kept_rows(inputs.scenario, every) if keep else 0
    width = sum(w for s, w in schema.SIGNALS if s in keep)
    time_width = schema.SIGNALS[0][1]
    per_run_chunk = 8 * (len(METRIC_COLUMNS) + len(inputs.vary)) + 1 + 8 + 2 * 8 * rows * len(schema.COLUMNS)
    split_tail = chunk_size is None
    if chunk_size is None:
        chunk_size = _default_chunk_size(n, local, workers)
        if keep:
            # with trajectories, chunks small enough that those in flight take at most a quarter
            chunk_size = max(1, min(chunk_size, limit // 4 // (in_flight * per_run_chunk)))
    else:
        chunk_size = count("chunk_size", chunk_size, 1)
    # the table: metrics, sampled values and status codes as collected, then the run
    # index, the status names and the (empty) messages of the assembled table
    status_chars = max(len(st) for st in schema.STATUS)
    per_run_table = 8 * (len(METRIC_COLUMNS) + len(inputs.vary)) + 1 + 8 + 4 * status_chars + 4 + 8
    table = n * per_run_table
    traj = n * rows * (width - time_width) * 8 + rows * time_width * 8 if keep else 0
    chunks = min(in_flight, math.ceil(n / chunk_size)) * min(chunk_size, n) * per_run_chunk
    need = table + traj + chunks
    if need > limit:
        size = _size
        parts = f"the run table {size(table)}"
        if keep:
            parts = (
                f"trajectories of {n} runs × {rows} samples × {width} values need {size(traj)}, "
                f"{parts}, the chunks in flight {size(chunks)}"
            )
            fix = "raise record_every, keep fewer signals, use metrics_only=True or raise max_memory"
        else:
            parts = f"a batch of {n} runs needs {parts} ({per_run_table} bytes a run) and {size(chunks)} in flight"
            fix = "run fewer runs or raise max_memory"
        raise ConfigError(f"{parts}: {size(need)} in all (max_memory = {size(limit)}): {fix}")
    return _Plan(keep, every, rows, chunk_size, in_flight, split_tail)


def _check_grid(vary: list[dict[str, Any]], metrics_only_is: str) -> None:
    """Refuses a variation of a :data:`GRID_FIELDS` field in a batch that keeps
    trajectories: the batch holds them in one ``(runs, samples)`` array, and a run
    with another grid would fail only once the chunks run, losing the finished ones."""
    for v in vary:
        if v["path"] in GRID_FIELDS:
            field = f"montecarlo.vary.{v['path']}"
            raise ConfigError(
                f"{field} = {distributions.parse(field, v['dist'])}: varies the number of samples a run "
                "records, and a batch that keeps trajectories needs the same number in every run: do not vary "
                f"{', '.join(GRID_FIELDS)} when keeping trajectories, or keep none ({metrics_only_is})"
            )


def _kept_rows(scenario: Scenario, every: int) -> int:
    """Rows a run of `scenario` keeps: every `every`-th of those it records."""
    return (_core.record_rows(scenario.to_json()) - 1) // every + 1


def _size(n: float) -> str:
    """A byte count for people: ``"437 B"``, ``"1.5 GiB"``, ``"407 TiB"``."""
    for k, unit in reversed(list(enumerate(("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")))[1:]):
        if n >= 1024**k:
            return f"{n / 1024**k:.3g} {unit}"
    return f"{int(n)} B"


def _default_chunk_size(n: int, local: bool, workers: int) -> int:
    # whole blocks of 8 runs (the vector path). Locally a chunk costs ~0.2 ms
    # against ~25 ms per block, and the workers finish up to a chunk apart, so
    # chunks are small: about 64 per worker, at most 32 blocks. An executor's
    # tasks cost more to ship: about 20 chunks in all, as many as 256 blocks.
    block = schema.BLOCK
    if local:
        return block * max(1, min(32, math.ceil(n / (block * 64 * workers))))
    return block * max(1, min(256, math.ceil(n / (block * 20))))


def _plan_chunks(n: int, chunk_size: int, split_tail: bool = False) -> Iterator[tuple[int, int]]:
    """The run ranges ``(start, stop)`` of the chunks, made as they are submitted.
    With `split_tail`, the runs past the last whole block (fewer than a block,
    run one by one by the core) come one per chunk: as one chunk they would run
    on one worker while the others idle (at n = 100 on two workers: twelve
    blocks, then four single runs on one of them)."""
    whole = n - n % schema.BLOCK if split_tail else n
    yield from ((s, min(s + chunk_size, whole)) for s in range(0, whole, chunk_size))
    yield from ((s, s + 1) for s in range(whole, n))


def _in_notebook() -> bool:
    """Whether this runs in a Jupyter kernel (JupyterLab, Notebook, VS Code, Colab,
    JupyterLite): the modules tqdm.autonotebook looks for."""
    return "ipykernel.zmqshell" in sys.modules or "IPython.utils._process_emscripten" in sys.modules


def _widgets() -> bool:
    """Whether tqdm can draw its notebook widget: ipywidgets importable, as
    ``tqdm.notebook`` finds it (without it tqdm.auto warns "IProgress not found"
    and draws nothing)."""
    try:
        # tqdm.notebook's ipywidgets import (None without ipywidgets), not in types-tqdm's stubs
        from tqdm.notebook import IProgress  # type: ignore[attr-defined]
    except Exception:  # an ipywidgets that fails to import is as good as none
        return False
    return IProgress is not None


def _interactive() -> bool:
    """A terminal or a Jupyter kernel (where stderr is no terminal but shows)."""
    if _in_notebook():
        return True
    stream = sys.stderr
    try:
        return stream is not None and stream.isatty()
    except (AttributeError, ValueError):  # replaced or closed
        return False


def _progress(total: int, enabled: bool, desc: str = "monte carlo", unit: str = "run"):
    """A progress bar, or None when `enabled` is false or nobody is looking
    (stderr redirected, no notebook). In Jupyter with ipywidgets it is tqdm's
    widget (tqdm.auto), else — a terminal, or a notebook without ipywidgets — the
    text bar, which Jupyter shows too, without tqdm's "IProgress not found".
    `desc` and `unit` are set before it is first drawn: a text bar in a
    notebook keeps every line it draws."""
    if not (enabled and _interactive()):
        return None
    from tqdm.std import tqdm as text

    options: dict[str, Any] = {"total": total, "unit": unit, "desc": desc, "smoothing": 0.1}
    if _in_notebook() and _widgets():
        from tqdm.auto import tqdm as auto

        try:
            return auto(**options)
        except ImportError:  # pragma: no cover - ipywidgets present but its widget fails
            _log.debug("tqdm's notebook widget failed; a text bar instead", exc_info=True)
    return text(**options)


def _executor_workers(executor: cf.Executor) -> int:
    """How many chunks `executor` runs at once: a ``concurrent.futures`` pool's
    workers, a Dask executor's threads over its workers, else the cores here."""
    count = getattr(executor, "_max_workers", None)
    if isinstance(count, int) and count > 0:
        return count
    client = getattr(executor, "_client", None)
    if client is not None:
        with contextlib.suppress(Exception):
            return max(1, sum(client.nthreads().values()))
    return os.cpu_count() or 1


class _Collector:
    """The batch's arrays, preallocated and filled in place as chunks finish (so a
    chunk is dropped as soon as it is copied, and nothing is concatenated): the
    metrics (one contiguous row per table column), the sampled values, the
    status codes, the messages and the kept trajectories."""

    def __init__(self, inputs: _Inputs, plan: _Plan):
        n = inputs.n
        self.n = n
        self.inputs = inputs
        self.failed = 0  # runs of chunks the executor failed to run
        self.metrics = np.empty((len(METRIC_COLUMNS), n))
        self.values = np.empty((len(inputs.vary), n))
        self.codes = np.empty(n, dtype=np.uint8)
        self.messages: dict[int, list[str]] = {}
        self.ranges: dict[int, int] = {}  # start → stop of each chunk collected
        self.rows = plan.rows
        self.signals: dict[str, np.ndarray] = {}
        self.columns: dict[str, tuple[int, int]] = {}
        col = 0
        for name, width in schema.SIGNALS:
            if name in plan.keep:
                self.columns[name] = (col, width)
                if name != schema.SIGNALS[0][0]:
                    shape = (n, plan.rows) if width == 1 else (n, plan.rows, width)
                    self.signals[name] = np.empty(shape)
            col += width
        self.time: np.ndarray | None = None
        self.time_run = n  # the run whose time axis `time` is (n: none yet)
        self.time_finite = False

    def add(self, out: dict[str, Any]) -> None:
        """Copies one chunk in; it counts once the copy is complete (a Ctrl-C in the
        middle leaves it uncounted, to be copied again)."""
        start = int(out["start"])
        m = len(out["status"])
        stop = start + m
        self.metrics[:, start:stop] = np.asarray(out["metrics"]).reshape(m, len(METRIC_COLUMNS)).T
        self.values[:, start:stop] = np.asarray(out["values"]).reshape(m, -1).T
        self.codes[start:stop] = out["status"]
        if self.columns:
            self._add_trajectories(start, np.asarray(out["trajectories"]))
        self.messages[start] = list(out["messages"])
        self.ranges[start] = stop

    def fail(self, start: int, stop: int, message: str) -> None:
        """Marks runs ``start..stop``, a chunk the executor failed to run, as
        :data:`FAILED` with `message`: no metrics, NaN trajectories, and the values
        the runs drew (a pure function of the seed and the run), so the table
        says which samples they were."""
        m = stop - start
        self.metrics[:, start:stop] = np.nan
        scenario, vary = self.inputs.scenario.to_json(), self.inputs.vary_json
        for i in range(start, stop):
            try:
                self.values[:, i] = _core.monte_carlo_sample(scenario, vary, self.inputs.seed, i)[0]
            except Exception:  # the draw itself fails: the row still says what happened
                _log.debug("run %d: its draw failed as well", i, exc_info=True)
                self.values[:, i] = np.nan
        self.codes[start:stop] = schema.STATUS.index(FAILED)
        for name in self.signals:
            self.signals[name][start:stop] = np.nan
        self.messages[start] = [message] * m
        self.ranges[start] = stop
        self.failed += m

    def _add_trajectories(self, start: int, data: np.ndarray) -> None:
        m = data.shape[0]
        if data.shape[1] == 0:  # no run of the chunk finished: nothing recorded
            data = np.full((m, self.rows, len(schema.COLUMNS)), np.nan)
        elif data.shape[1] != self.rows:
            raise ConfigError(
                f"trajectories need the same number of samples in every run ({self.rows} for the scenario, "
                f"{data.shape[1]} in runs from {start} on): do not vary simulation.dt, simulation.duration or "
                "simulation.record_every"
            )
        for name, (col, width) in self.columns.items():
            if name in self.signals:
                self.signals[name][start : start + m] = data[:, :, col] if width == 1 else data[:, :, col : col + width]
        # one time axis: the first finished run's (a failed run's samples are NaN),
        # else the first run's
        col = self.columns[schema.SIGNALS[0][0]][0]
        finite = np.flatnonzero(np.isfinite(data[:, :, col]).all(axis=1))
        k = int(finite[0]) if len(finite) else 0
        if (bool(len(finite)), -(start + k)) > (self.time_finite, -self.time_run):
            self.time = data[k, :, col].copy()
            self.time_run, self.time_finite = start + k, bool(len(finite))

    def result(self, inputs: _Inputs, partial: bool) -> MonteCarloResult:
        """The collected chunks, in run order, as one :class:`MonteCarloResult`."""
        starts = sorted(self.ranges)
        whole = sum(self.ranges[s] - s for s in starts) == self.n
        if whole:
            run = np.arange(self.n, dtype=np.int64)
            metrics, values, codes = self.metrics, self.values, self.codes
        else:
            pieces: list[ArrayLike] = [np.arange(s, self.ranges[s], dtype=np.int64) for s in starts]
            run = np.concatenate(pieces or [[]]).astype(np.int64)
            metrics, values, codes = self.metrics[:, run], self.values[:, run], self.codes[run]
        table: dict[str, np.ndarray] = {"run": run}
        for j, v in enumerate(inputs.vary):
            table[v["path"]] = values[j]
        # the core reports a status by its code, the index into schema.STATUS
        table["status"] = np.array(schema.STATUS, dtype=str)[codes] if len(codes) else np.zeros(0, dtype=str)
        table["message"] = np.array([m for s in starts for m in self.messages[s]], dtype=str)
        for k, col in enumerate(METRIC_COLUMNS):
            table[col] = metrics[k]
        trajectories = None
        if self.columns:
            time = schema.SIGNALS[0][0]
            trajectories = {}
            for name in self.columns:
                if name == time:
                    rows = self.rows if len(run) else 0
                    t = self.time if self.time is not None else np.full(rows, np.nan)
                    trajectories[name] = t if len(run) else np.zeros((0, 0))
                else:
                    trajectories[name] = self.signals[name] if whole else self.signals[name][run]
        return MonteCarloResult(table, inputs.scenario, inputs.vary, inputs.seed, inputs.n, partial, trajectories)


def _run_chunks(
    executor: cf.Executor,
    tasks: Iterator[tuple[Any, ...]],
    in_flight: int,
    collect: Callable[[dict[str, Any]], None],
    bar: Any,
    fn: Callable[..., dict[str, Any]] = run_chunk,
    fail: Callable[[tuple[Any, ...], str], None] | None = None,
) -> bool:
    """Runs one `fn` (:func:`run_chunk`, or :func:`ftsc.evaluate.run_set_chunk`)
    per task (its arguments), at most `in_flight` at a time (a new one as one
    finishes), and hands each finished chunk to `collect`.

    Returns whether the batch was stopped. On Ctrl-C (in this thread, or a chunk
    the core stopped) every chunk that finished is still collected, those not
    started are cancelled and those running are dropped. When the executor fails
    a chunk (its future raises: a killed worker, a lost Dask task), ``fail(task,
    message)`` marks its runs, no chunk is started after it, those running are
    waited for and collected (or marked, if they fail too), and a
    ``RuntimeWarning`` says so; if no chunk finished at all there is nothing to
    keep, and the executor's error is raised. Any other error (in `collect`, say)
    is raised; chunks not started are cancelled, and those running end on their
    own (``_core.cancel_running`` would stop every ftsc call of the process,
    other threads' too, which only Ctrl-C is meant to do)."""
    waiting: dict[cf.Future, tuple[Any, ...]] = {}  # submitted, not yet collected → its task
    tasks = iter(tasks)
    errors: list[BaseException] = []  # the executor's, in the order they came
    failed_runs = collected = 0
    try:
        more = True
        while True:
            while more and not errors and len(waiting) < in_flight:
                args = next(tasks, None)
                if args is None:
                    more = False
                    break
                try:
                    waiting[executor.submit(fn, *args)] = args
                except Exception as e:  # a broken pool refuses new work: the chunk never started
                    errors.append(e)
            if not waiting:
                break
            finished, _ = cf.wait(waiting, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                if fut.cancelled():  # after a failure, one that had not started
                    del waiting[fut]
                    continue
                try:
                    out = fut.result()  # a chunk the core stopped raises KeyboardInterrupt here
                except Exception as e:
                    if not errors:
                        # as on Ctrl-C, no chunk starts after it; those running may still finish
                        for other in waiting:
                            other.cancel()
                    errors.append(e)
                    args = waiting[fut]
                    if fail is not None:
                        fail(args, f"executor failed: {_describe(e)}")
                    failed_runs += args[4] - args[3]
                    del waiting[fut]
                    continue
                collect(out)
                collected += 1
                del waiting[fut]
                if bar is not None:
                    bar.update(len(out["status"]))
    except KeyboardInterrupt:
        # chunks on other threads do not see the signal: stop them in the core
        _core.cancel_running()
        for fut in waiting:
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                collect(fut.result())
            else:
                fut.cancel()
        return True
    except BaseException:
        for fut in waiting:
            fut.cancel()
        raise
    if not errors:
        return False
    if not collected:
        raise errors[0]
    warnings.warn(
        f"the executor failed ({_describe(errors[0])}): the batch stopped and keeps the chunks that finished "
        f"(partial = True); the {failed_runs} runs of the chunks it failed are marked 'failed' and the chunks "
        "not started are missing (run the batch again for them: the same seed gives the same runs, bit for bit)",
        RuntimeWarning,
        stacklevel=3,
    )
    return True


def _describe(error: BaseException) -> str:
    """An executor's error as one line of a message: ``"BrokenProcessPool: A process …"``."""
    text = one_line(error)
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


@contextlib.contextmanager
def _local_executor(workers: int) -> Iterator[cf.Executor]:
    """`workers` threads, each running whole chunks on one Rust thread, so no
    chunk ends in a barrier that idles the other cores."""
    pool = cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="ftsc-batch")
    try:
        yield pool
    finally:
        # after Ctrl-C the chunks not started are dropped; running ones were told to
        # stop (_core.cancel_running) and are not waited for
        pool.shutdown(wait=False, cancel_futures=True)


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
        Number of runs (default: the table's; one of the two is needed).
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
        Results are identical in every case. It must be an instance of
        ``concurrent.futures.Executor`` (a ``distributed.Client`` is not: pass its
        ``get_executor()``).
    chunk_size : int, optional
        Runs per chunk (progress and Ctrl-C act between chunks). By default
        whole blocks of eight runs (the vector path), sized to the batch and the
        workers, and the runs past the last whole block one per chunk, so that
        the workers share them.
    progress : bool
        Show a progress bar (tqdm: a widget in Jupyter with ipywidgets, else text;
        only on a terminal or in a notebook).
    metrics_only : bool
        False keeps every `record_every`-th recorded sample of the chosen
        `signals` (default: all) per run, in ``trajectories``. Every run then
        needs the same grid, so `vary` may not vary the fields that set it
        (``simulation.dt``, ``simulation.duration``, ``simulation.record_every``).
        Runs that do not finish (``invalid``, ``diverged``, ``failed``) keep no
        samples: NaN in every row, ``t = 0`` included (see
        :meth:`MonteCarloResult.to_xarray`).
    record_every : int
        Decimation of the kept trajectories.
    signals : sequence of str, optional
        Names of :data:`ftsc.SIGNALS` to keep.
    max_memory : int
        Bytes the batch may take: the run table, the kept trajectories and the
        chunks in flight (messages of runs that did not finish come on top);
        checked before anything runs.

    Returns
    -------
    MonteCarloResult
        One row per run of the chunks that ran, in run order. Ctrl-C stops the batch: no chunk is started
        after it, and every run of the chunks that had finished comes back, with
        ``partial = True`` (chunks still running are dropped). A chunk the
        executor fails to run (a killed worker: ``BrokenProcessPool``) stops the
        batch the same way, but the chunks running are waited for, the failed
        chunks' runs come back with status ``failed`` and the message
        ``executor failed: <the error>``, and a ``RuntimeWarning`` says so; when
        no chunk finished at all, the executor's error is raised.

    Raises
    ------
    ConfigError
        For bad arguments (``n``, ``seed``, ``threads``, ``chunk_size``,
        ``record_every`` must be whole numbers), no ``n`` given or in the table,
        an unknown or non-numeric varied field, a distribution that does not parse
        or whose parameters are invalid, a varied grid field with trajectories
        kept, an `executor` that is no ``concurrent.futures.Executor``, or a batch
        that would not fit in `max_memory`.
    """
    _check_executor(executor)
    local = executor is None
    inputs = _resolve_inputs(scenario, n, seed, vary, threads, local)
    workers = (inputs.threads or os.cpu_count() or 1) if executor is None else _executor_workers(executor)
    plan = _plan(inputs, metrics_only, record_every, signals, chunk_size, local, workers, max_memory)
    # locally every worker thread runs its chunks on one Rust thread
    per_chunk = 1 if local else inputs.threads
    base = inputs.scenario.to_json()
    tasks = (
        (base, inputs.vary_json, inputs.seed, a, b, per_chunk, plan.every)
        for a, b in _plan_chunks(inputs.n, plan.chunk_size, plan.split_tail)
    )
    collector = _Collector(inputs, plan)
    _log.debug(
        "monte_carlo %r: %d runs, seed %d, chunks of %d, %d workers (%s)",
        inputs.scenario.name,
        inputs.n,
        inputs.seed,
        plan.chunk_size,
        workers,
        "local threads" if local else type(executor).__name__,
    )
    bar = _progress(inputs.n, progress)
    try:
        with _local_executor(workers) if executor is None else contextlib.nullcontext(executor) as ex:
            partial = _run_chunks(
                ex,
                tasks,
                plan.in_flight,
                collector.add,
                bar,
                fail=lambda args, why: collector.fail(args[3], args[4], why),
            )
    finally:
        if bar is not None:
            bar.close()
    result = collector.result(inputs, partial)
    if partial:
        _log.info("monte_carlo %r stopped: %d of %d runs finished", inputs.scenario.name, len(result), inputs.n)
    return result
