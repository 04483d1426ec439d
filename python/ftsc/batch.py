"""Monte Carlo batches: scenario fields drawn from distributions, run in parallel
in the Rust core (rayon, GIL released), optionally handed in chunks to any
``concurrent.futures.Executor`` — e.g. a Dask cluster's ``client.get_executor()``.

Run ``i`` draws its values from a counter-based generator keyed by ``(seed, i)``,
so a batch is bit-identical whatever the thread count, the chunking or the
executor, and run ``i`` equals ``ftsc.simulate(result.scenario_of(i))``.
"""

from __future__ import annotations

import ast
import concurrent.futures as cf
import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, schema
from .errors import ConfigError
from .result import COLUMNS, SIGNALS
from .scenario import Scenario, ScenarioLike, as_scenario
from .schema import PLANT_OVERRIDES

__all__ = [
    "Distribution",
    "uniform",
    "normal",
    "relative",
    "choice",
    "monte_carlo",
    "MonteCarloResult",
    "run_chunk",
    "load_montecarlo",
]

METRICS, STATUS = schema.METRICS, schema.STATUS
METRIC_COLUMNS: tuple[str, ...] = schema.metric_columns()


# --- distributions -------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """How one field is drawn; build with :func:`uniform`, :func:`normal`,
    :func:`relative` or :func:`choice` (or their string forms in TOML)."""

    dist: str
    params: tuple[tuple[str, Any], ...]

    def spec(self) -> dict[str, Any]:
        d = {"dist": self.dist}
        d.update({k: list(v) if isinstance(v, tuple) else v for k, v in self.params if v is not None})
        return d

    def __str__(self) -> str:
        p = dict(self.params)
        if self.dist == "uniform":
            return f"uniform({p['low']}, {p['high']})"
        if self.dist == "relative":
            return f"relative({p['fraction']})"
        if self.dist == "choice":
            return f"choice({list(p['values'])})"
        extra = "".join(f", {k}={p[k]}" for k in ("low", "high") if p.get(k) is not None)
        return f"normal({p['mean']}, {p['sd']}{extra})"


def uniform(low: float, high: float) -> Distribution:
    """Uniform on ``[low, high)``."""
    return Distribution("uniform", (("low", float(low)), ("high", float(high))))


def normal(mean: float, sd: float, low: float | None = None, high: float | None = None) -> Distribution:
    """Normal, optionally truncated to ``[low, high]`` (by rejection)."""
    f = lambda x: None if x is None else float(x)  # noqa: E731
    return Distribution("normal", (("mean", float(mean)), ("sd", float(sd)), ("low", f(low)), ("high", f(high))))


def relative(fraction: float) -> Distribution:
    """Uniform within ``±fraction`` of the field's nominal value."""
    return Distribution("relative", (("fraction", float(fraction)),))


def choice(values: Sequence[float]) -> Distribution:
    """One of `values`, each equally likely."""
    return Distribution("choice", (("values", tuple(float(v) for v in values)),))


_FACTORIES = {"uniform": uniform, "normal": normal, "relative": relative, "choice": choice}


def _check_params(field: str, d: Distribution) -> Distribution:
    p = dict(d.params)
    bad = lambda why: ConfigError(f"{field} = {d}: {why}")  # noqa: E731
    finite = lambda *xs: all(x is None or math.isfinite(x) for x in xs)  # noqa: E731
    if d.dist == "uniform" and not (finite(p["low"], p["high"]) and p["low"] < p["high"]):
        raise bad("uniform(low, high) needs finite low < high")
    if d.dist == "normal":
        if not (finite(p["mean"], p["sd"]) and p["sd"] > 0):
            raise bad("normal(mean, sd) needs a finite mean and sd > 0")
        lo, hi = p.get("low"), p.get("high")
        if not finite(lo, hi) or (lo is not None and hi is not None and lo >= hi):
            raise bad("the truncation bounds need finite low < high")
    if d.dist == "relative" and not (finite(p["fraction"]) and 0 <= p["fraction"] < 1):
        raise bad("relative(fraction) needs 0 <= fraction < 1")
    if d.dist == "choice" and not (p["values"] and finite(*p["values"])):
        raise bad("choice([...]) needs at least one value, all finite")
    return d


def parse_distribution(field: str, spec: Any) -> Distribution:
    """A :class:`Distribution` from itself, a string such as ``"uniform(1, 2)"``,
    ``"normal(0, 1, low=0)"``, ``"relative(0.2)"`` (or ``"relative(±0.2)"``),
    ``"choice([5, 7, 9])"``, or a table ``{dist = "uniform", low = 1, high = 2}``."""
    if isinstance(spec, Distribution):
        return _check_params(field, spec)
    try:
        if isinstance(spec, str):
            call = ast.parse(spec.replace("±", "").strip(), mode="eval").body
            if not isinstance(call, ast.Call) or not isinstance(call.func, ast.Name):
                raise ValueError
            name = call.func.id
            args = [ast.literal_eval(a) for a in call.args]
            kwargs = {k.arg: ast.literal_eval(k.value) for k in call.keywords}
        elif isinstance(spec, Mapping):
            kwargs = dict(spec)
            name = kwargs.pop("dist", None)
            args = []
        else:
            raise ValueError
        if name not in _FACTORIES:
            raise ConfigError(f"{field} = {spec!r}: unknown distribution {name!r}; use one of {', '.join(_FACTORIES)}")
        return _check_params(field, _FACTORIES[name](*args, **kwargs))
    except ConfigError:
        raise
    except (ValueError, TypeError, SyntaxError) as e:
        raise ConfigError(
            f"{field} = {spec!r}: not a distribution ({e}); write uniform(low, high), normal(mean, sd[, low, high]), "
            "relative(fraction) or choice([v1, v2, ...])"
        ) from None


def vary_spec(scenario: Scenario, vary: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Checks each path against the scenario (unknown keys get a suggestion) and
    each distribution's parameters; returns the core's JSON-ready list."""
    if not isinstance(vary, Mapping):
        raise ConfigError(f"montecarlo.vary = {vary!r}: must be a table of field path → distribution")
    out = []
    for path, spec in vary.items():
        field = f"montecarlo.vary.{path}"
        d = parse_distribution(field, spec)
        parts = str(path).split(".")
        try:
            if parts[0] == "plant" and len(parts) == 2 and parts[1] in PLANT_OVERRIDES:
                nominal = scenario[f"vehicle.{parts[1]}"]
            else:
                nominal = scenario[path]
        except (KeyError, IndexError, ValueError, TypeError):
            try:  # let the scenario's own checks name the bad key
                scenario.replace({path: 0.0})
            except ConfigError as e:
                raise ConfigError(f"{field}: {e}") from None
            raise ConfigError(f"{field}: no such field") from None
        if isinstance(nominal, bool) or not isinstance(nominal, (int, float)):
            raise ConfigError(f"{field}: {path} = {nominal!r} is not a number; vary numeric fields only (arrays by index, e.g. initial.position.0)")
        out.append({"path": str(path), "dist": d.spec()})
    return out


# --- the batch ------------------------------------------------------------------------
def run_chunk(scenario_json: str, vary_json: str, seed: int, start: int, stop: int, threads: int = 1,
              trajectory_every: int = 0) -> dict[str, Any]:
    """Runs ``start..stop`` of a batch: a pure top-level function of plain data, the
    unit of work handed to an executor. Returns numpy arrays and a list of messages."""
    out = _core.monte_carlo_chunk(scenario_json, vary_json, int(seed), int(start), int(stop), int(threads), int(trajectory_every))
    out["start"] = start
    return out


class MonteCarloResult:
    """The outcome of :func:`monte_carlo`: one row per finished run.

    ``table`` is a dict of numpy arrays: ``run`` (index), one column per varied
    path, ``status`` (``"ok"``, ``"invalid"``, ``"diverged"``, ``"failed"``),
    ``message``, and every SPEC §12 metric per channel (``IAE.x``, …,
    ``chattering.tau_z``). ``partial`` is True when the batch was stopped early.
    """

    def __init__(self, table: dict[str, np.ndarray], scenario: Scenario, vary: list[dict[str, Any]], seed: int,
                 n: int, partial: bool = False, trajectories: dict[str, np.ndarray] | None = None):
        self.table = table
        self.scenario = scenario
        self.vary = vary
        self.seed = int(seed)
        self.n = int(n)
        self.partial = bool(partial)
        self.trajectories = trajectories

    # --- access ---------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.table["run"])

    def __getitem__(self, column: str) -> np.ndarray:
        return self.table[column]

    @property
    def paths(self) -> list[str]:
        return [v["path"] for v in self.vary]

    @property
    def ok(self) -> np.ndarray:
        return self.table["status"] == "ok"

    @property
    def failure_rate(self) -> float:
        return float(np.mean(~self.ok)) if len(self) else float("nan")

    def metric(self, name: str) -> np.ndarray:
        """``(runs, 6)`` array of one metric over its channels."""
        chans = schema.metric_channels(name)
        return np.column_stack([self.table[f"{name}.{c}"] for c in chans])

    def scenario_of(self, run: int) -> Scenario:
        """The sampled scenario of run `run` (``ftsc.simulate`` of it reproduces the run)."""
        _, sc_json, message = _core.monte_carlo_sample(self.scenario.to_json(), json.dumps(self.vary), self.seed, int(run))
        if sc_json is None:
            raise ConfigError(f"run {run}: {message}")
        return Scenario(json.loads(sc_json))

    def __repr__(self) -> str:
        state = ", partial" if self.partial else ""
        return f"<MonteCarloResult {self.scenario.name!r}: {len(self)}/{self.n} runs, {self.failure_rate:.1%} failed{state}>"

    # --- summaries --------------------------------------------------------------------
    def summary(self, columns: Sequence[str] | None = None, percentiles=(5, 50, 95)):
        """Mean, std, min, percentiles and max of each metric column over the
        successful runs (a DataFrame with pandas, else a dict of dicts)."""
        cols = list(columns) if columns is not None else [c for c in METRIC_COLUMNS if c in self.table]
        ok = self.ok
        stats: dict[str, dict[str, float]] = {}
        for c in cols:
            x = self.table[c][ok]
            x = x[np.isfinite(x)]
            row = {"count": float(x.size)}
            if x.size:
                row.update(mean=float(x.mean()), std=float(x.std(ddof=1)) if x.size > 1 else 0.0, min=float(x.min()))
                row.update({f"p{p}": float(np.percentile(x, p)) for p in percentiles})
                row["max"] = float(x.max())
            stats[c] = row
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover
            return stats
        return pd.DataFrame(stats).T

    def worst(self, by: str = "IAE.x", k: int = 5) -> np.ndarray:
        """Run indices of the `k` worst successful runs by column `by` (largest first)."""
        ok = np.flatnonzero(self.ok)
        vals = self.table[by][ok]
        order = np.argsort(-np.nan_to_num(vals, nan=-np.inf), kind="stable")[:k]
        return self.table["run"][ok[order]]

    def report(self, by: str = "IAE.x") -> str:
        """A few lines for a terminal: counts, failure rate, a metric's spread, worst runs."""
        lines = [repr(self)]
        counts = {s: int(np.sum(self.table["status"] == s)) for s in STATUS}
        lines.append("status: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        if np.any(self.ok):
            x = self.table[by][self.ok]
            lines.append(f"{by}: mean {np.nanmean(x):.4g}, std {np.nanstd(x):.4g}, p5 {np.nanpercentile(x, 5):.4g}, "
                         f"p95 {np.nanpercentile(x, 95):.4g}")
            lines.append(f"worst runs by {by}: {', '.join(map(str, self.worst(by)))}")
        bad = np.flatnonzero(~self.ok)[:3]
        for i in bad:
            lines.append(f"run {self.table['run'][i]} {self.table['status'][i]}: {self.table['message'][i]}")
        return "\n".join(lines)

    # --- conversions --------------------------------------------------------------------
    def to_pandas(self):
        import pandas as pd

        df = pd.DataFrame({k: v for k, v in self.table.items()})
        df.attrs.update(scenario=self.scenario.name, seed=self.seed, n=self.n, partial=self.partial)
        return df

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the table to ``.parquet`` (needs pyarrow), ``.csv`` or ``.npz``; the
        scenario, seed and distributions go along (Parquet/npz metadata, a CSV
        header comment), so :func:`load_montecarlo` restores everything."""
        p = Path(path)
        meta = json.dumps({"scenario": self.scenario.to_dict(), "vary": self.vary, "seed": self.seed, "n": self.n,
                           "partial": self.partial})
        if p.suffix == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.table({k: v for k, v in self.table.items()})
            table = table.replace_schema_metadata({b"ftsc": meta.encode()})
            pq.write_table(table, p)
        elif p.suffix == ".csv":
            import pandas as pd

            with p.open("w", encoding="utf-8", newline="") as f:
                f.write(f"# ftsc {meta}\n")
                pd.DataFrame(self.table).to_csv(f, index=False)
        elif p.suffix == ".npz":
            np.savez_compressed(p, __meta__=np.array(meta), **self.table)
        else:
            raise ValueError(f"{p}: use a .parquet, .csv or .npz file name")
        return p


def load_montecarlo(path: str | os.PathLike[str]) -> MonteCarloResult:
    """Reads a table written by :meth:`MonteCarloResult.save`."""
    p = Path(path)
    if p.suffix == ".parquet":
        import pyarrow.parquet as pq

        t = pq.read_table(p)
        meta = json.loads(t.schema.metadata[b"ftsc"])
        table = {name: t.column(name).to_numpy(zero_copy_only=False) for name in t.column_names}
    elif p.suffix == ".csv":
        import pandas as pd

        with p.open(encoding="utf-8") as f:
            first = f.readline()
            meta = json.loads(first[len("# ftsc "):])
            df = pd.read_csv(f, keep_default_na=False, na_values={c: ["", "NaN", "nan"] for c in METRIC_COLUMNS})
        table = {c: df[c].to_numpy() for c in df.columns}
    elif p.suffix == ".npz":
        with np.load(p, allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            table = {k: z[k] for k in z.files if k != "__meta__"}
    else:
        raise ValueError(f"{p}: not a .parquet, .csv or .npz file")
    table["status"] = np.asarray(table["status"]).astype(str)
    table["message"] = np.asarray(table["message"]).astype(str)
    table["run"] = np.asarray(table["run"]).astype(np.int64)
    for c in table:
        if c not in ("status", "message", "run"):
            table[c] = np.asarray(table[c], dtype=np.float64)
    return MonteCarloResult(table, Scenario(meta["scenario"]), meta["vary"], meta["seed"], meta["n"], meta["partial"])


def _progress(total: int, enabled: bool):
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover
        tqdm = None
    show = enabled and tqdm is not None and sys.stderr.isatty()
    if not show:
        return None
    return tqdm(total=total, unit="run", desc="monte carlo", smoothing=0.1)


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
    """Runs `n` randomized copies of `scenario` and returns a :class:`MonteCarloResult`.

    `vary` maps field paths to distributions: ``{"plant.m": ftsc.relative(0.2),
    "controller.position.alpha": "uniform(1, 2)"}``; without it (and without `n`,
    `seed`) the scenario's ``[montecarlo]`` table is used. Varying a ``plant.*``
    field changes the simulated vehicle only, the controller keeps ``[vehicle]``
    (model mismatch); varying ``vehicle.*`` changes both.

    `threads` is the number of threads (default: all cores locally; with an
    `executor`, the Rust threads of each task, default 1). `executor` is any ``concurrent.futures.Executor``
    (a Dask ``client.get_executor()``, a ``ProcessPoolExecutor``); chunks of plain
    data go to :func:`run_chunk`. Results are identical in every case.

    With ``metrics_only=False`` every `record_every`-th recorded sample of the
    chosen `signals` (default: all) is kept per run; the memory this needs is
    checked against `max_memory` (bytes) before anything runs. Ctrl-C stops at the
    next chunk and returns the finished runs with ``partial = True``.
    """
    sc = as_scenario(scenario)
    mc = sc.montecarlo
    n = int(mc.get("n", 0) if n is None else n)
    seed = int(mc.get("seed", 0) if seed is None else seed)
    if n < 0:
        raise ConfigError(f"n = {n}: the number of runs must be >= 0")
    if not 0 <= seed < 2**64:
        raise ConfigError(f"seed = {seed}: must be an integer in [0, 2^64)")
    vary_list = vary_spec(sc, mc.get("vary", {}) if vary is None else vary)
    vary_json = json.dumps(vary_list)
    if threads is not None and threads < 0:
        raise ConfigError(f"threads = {threads}: must be >= 1 (or None for all cores)")
    threads = (1 if executor is not None else 0) if threads is None else int(threads)

    keep: list[str] = []
    every = 0
    if not metrics_only:
        names = [s for s, _ in SIGNALS]
        keep = list(signals) if signals is not None else names
        for s in keep:
            if s not in names:
                raise ConfigError(f"signals: unknown signal {s!r} (choose from {', '.join(names)})")
        if "t" not in keep:
            keep.insert(0, "t")
        if record_every < 1:
            raise ConfigError(f"record_every = {record_every}: must be >= 1")
        every = int(record_every)
        rows = (round(sc["simulation.duration"] / sc["simulation.dt"]) // sc["simulation.record_every"]) // every + 1
        width = sum(w for s, w in SIGNALS if s in keep)
        need = n * rows * width * 8
        if need > max_memory:
            raise ConfigError(
                f"trajectories of {n} runs × {rows} samples × {width} values need {need / 2**30:.2f} GiB "
                f"(max_memory = {max_memory / 2**30:.2f} GiB): raise record_every, keep fewer signals, "
                "or use metrics_only=True"
            )

    workers = threads or os.cpu_count() or 1  # local worker threads (without an executor)
    if chunk_size is None:
        # whole blocks of 8 runs (the vector path). Locally a chunk costs ~0.2 ms
        # against ~25 ms per block, and the workers finish up to a chunk apart, so
        # chunks are small: about 64 per worker, at most 32 blocks. An executor's
        # tasks cost more to ship: about 20 chunks in all, as many as 256 blocks.
        if executor is None:
            chunk_size = 8 * max(1, min(32, math.ceil(n / (8 * 64 * workers))))
        else:
            chunk_size = 8 * max(1, min(256, math.ceil(n / 160)))
    if chunk_size < 1:
        raise ConfigError(f"chunk_size = {chunk_size}: must be >= 1")
    chunks = [(s, min(s + chunk_size, n)) for s in range(0, n, chunk_size)]
    base_json = sc.to_json()
    done: list[dict[str, Any]] = []
    partial = False
    bar = _progress(n, progress)
    futures: list[cf.Future] = []
    try:
        if executor is None:
            # `threads` workers, each running whole chunks on one Rust thread: no
            # chunk ends in a barrier that idles the other cores
            own = cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="ftsc-batch")
            try:
                futures = [own.submit(run_chunk, base_json, vary_json, seed, a, b, 1, every) for a, b in chunks]
                for fut in cf.as_completed(futures):
                    out = fut.result()
                    done.append(out)
                    if bar is not None:
                        bar.update(len(out["status"]))
            finally:
                # on Ctrl-C the chunks not started are dropped; running ones finish
                # in the background and are not waited for
                own.shutdown(wait=False, cancel_futures=True)
        else:
            futures = [executor.submit(run_chunk, base_json, vary_json, seed, a, b, threads, every) for a, b in chunks]
            for fut in cf.as_completed(futures):
                out = fut.result()
                done.append(out)
                if bar is not None:
                    bar.update(len(out["status"]))
    except KeyboardInterrupt:
        partial = True
        for fut in futures:
            fut.cancel()
    finally:
        if bar is not None:
            bar.close()
    done.sort(key=lambda c: c["start"])
    return _assemble(done, sc, vary_list, seed, n, partial, keep)


def _assemble(chunks: list[dict[str, Any]], sc: Scenario, vary: list[dict[str, Any]], seed: int, n: int,
              partial: bool, keep: list[str]) -> MonteCarloResult:
    nv = len(vary)
    runs = [np.arange(c["start"], c["start"] + len(c["status"]), dtype=np.int64) for c in chunks]
    run = np.concatenate(runs) if runs else np.zeros(0, dtype=np.int64)
    values = np.concatenate([c["values"] for c in chunks]) if chunks else np.zeros((0, nv))
    status_codes = np.concatenate([c["status"] for c in chunks]) if chunks else np.zeros(0, dtype=np.uint8)
    metrics = np.concatenate([c["metrics"] for c in chunks]) if chunks else np.zeros((0, 8, 6))
    table: dict[str, np.ndarray] = {"run": run}
    for j, v in enumerate(vary):
        table[v["path"]] = values[:, j]
    table["status"] = np.array(STATUS, dtype=str)[status_codes] if len(status_codes) else np.zeros(0, dtype=str)
    table["message"] = np.array([m for c in chunks for m in c["messages"]], dtype=str)
    flat = metrics.reshape(len(run), 48)
    for k, col in enumerate(METRIC_COLUMNS):
        table[col] = flat[:, k].copy()
    traj = None
    if keep:
        data = np.concatenate([c["trajectories"] for c in chunks]) if chunks else np.zeros((0, 0, len(COLUMNS)))
        traj, col = {}, 0
        for name, width in SIGNALS:
            if name in keep:
                traj[name] = data[:, :, col] if width == 1 else data[:, :, col : col + width]
            col += width
        if "t" in traj and len(traj["t"]):
            ok = status_codes == 0
            traj["t"] = traj["t"][np.argmax(ok)] if ok.any() else traj["t"][0]
    return MonteCarloResult(table, sc, vary, seed, n, partial, traj)
