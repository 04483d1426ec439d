"""``ftsc.evaluate``: explicit parameter sets of a scenario, each run over the same
Monte Carlo samples (common random numbers), for comparing and tuning gains.

Set ``k`` is the scenario with the set's fields changed (``Scenario.replace``);
its sample ``j`` is run ``j`` of a Monte Carlo batch of that scenario with the
given `vary` and `seed`. Run ``j`` draws its values from ``(seed, j)`` alone
(docs/semantics.md §22), so sample ``j`` is the same draw — the same mass, the
same disturbance phase, the same sensor noise — for every set, and row ``(k, j)``
is bit-identical to ``ftsc.simulate(result.scenario_of(k, j))``. The chunks of
every set go to one executor together (:func:`ftsc.montecarlo._run_chunks`), so
the cores stay busy even when each set has only a few samples.
"""

from __future__ import annotations

import ast
import concurrent.futures as cf
import contextlib
import dataclasses
import math
import os
import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, schema
from .distributions import _checked_nominal
from .errors import ConfigError, did_you_mean, quote
from .errors import name as named
from .montecarlo import (
    _check_executor,
    _Collector,
    _executor_workers,
    _Inputs,
    _kept_rows,
    _local_executor,
    _plan,
    _progress,
    _resolve_inputs,
    _run_chunks,
    run_chunk,
)
from .montecarlo_result import METRIC_COLUMNS, MonteCarloResult
from .scenario import N_LIMIT, Scenario, ScenarioLike, as_scenario, count
from .table import Table

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    import pandas

__all__ = [
    "EvaluateResult",
    "Expression",
    "aggregate",
    "evaluate",
    "parameter_sets",
    "run_set_chunk",
    "saturation_time",
]

#: The status of the runs of a parameter set whose scenario is invalid.
INVALID = "invalid"
#: The status of a run whose state diverged.
DIVERGED = "diverged"
# the index columns of the table
_SET, _SAMPLE = "set", "sample"


def run_set_chunk(
    scenario_json: str,
    vary_json: str,
    seed: int,
    start: int,
    stop: int,
    threads: int,
    trajectory_every: int,
    set_index: int,
) -> dict[str, Any]:
    """Samples ``start..stop`` of parameter set `set_index`: :func:`ftsc.montecarlo.run_chunk`
    with the set's scenario, its output tagged with ``"set"``. A top-level function
    of plain data, so any executor can ship it."""
    out = run_chunk(scenario_json, vary_json, seed, start, stop, threads, trajectory_every)
    out["set"] = int(set_index)
    return out


def _plain(value: Any) -> Any:
    # numpy scalars as Python values, so a scenario takes them and JSON writes them
    return value.item() if isinstance(value, np.generic) else value


def parameter_sets(params: Any) -> tuple[list[str], list[dict[str, Any]]]:
    """The field paths and the parameter sets of `params`, in order.

    Parameters
    ----------
    params : mapping, Table, DataFrame or sequence of mappings
        Field path → array of K values (``{"controller.position.alpha": [1, 2]}``);
        an :class:`ftsc.Table` or a pandas DataFrame whose columns are field paths,
        one row per set; or a list of K mappings field path → value, all with the
        same paths (``[{}]`` is one set: the scenario as it is).

    Returns
    -------
    (paths, sets)
        The paths, and one ``{path: value}`` per set.

    Raises
    ------
    ConfigError
        For another type, a path that is not a string, arrays of different
        lengths, or sets with different paths.
    """
    if isinstance(params, Table):
        params = {c: params[c] for c in params.columns}
    elif type(params).__module__.startswith("pandas") and hasattr(params, "to_dict"):
        params = params.to_dict(orient="list")  # a DataFrame: its columns
    if isinstance(params, Mapping):
        paths = list(params)
        if not paths:
            raise ConfigError(
                "params = {}: no field to set; give path → array of values, or [{}] for the scenario alone"
            )
        columns = []
        for p in paths:
            _path(p)
            v = params[p]
            if isinstance(v, (str, bytes, Mapping)) or not isinstance(v, (Sequence, np.ndarray)):
                raise ConfigError(
                    f"params.{named(p)} = {quote(v)}: must be an array of values, one per parameter set "
                    f"(for one set: [{quote(v)}])"
                )
            columns.append([_plain(x) for x in (v.tolist() if isinstance(v, np.ndarray) else v)])
        lengths = {len(c) for c in columns}
        if len(lengths) > 1:
            sizes = ", ".join(f"{named(p)} {len(c)}" for p, c in zip(paths, columns))
            raise ConfigError(f"params: the arrays must have one value per set, all of one length (here {sizes})")
        k = lengths.pop()
        if k == 0:
            raise ConfigError("params: the arrays are empty (no parameter set)")
        return paths, [{p: c[i] for p, c in zip(paths, columns)} for i in range(k)]
    if isinstance(params, Sequence) and not isinstance(params, (str, bytes)):
        if not params:
            raise ConfigError("params = []: no parameter set (give [{}] for the scenario alone)")
        sets = []
        for i, s in enumerate(params):
            if not isinstance(s, Mapping):
                raise ConfigError(
                    f"params[{i}] = {quote(s)}: each parameter set must be a mapping of field path → value"
                )
            for p in s:
                _path(p)
            sets.append({p: _plain(v) for p, v in s.items()})
        paths = list(sets[0])
        for i, s in enumerate(sets[1:], 1):
            if set(s) != set(paths):
                diff = sorted(set(s) ^ set(paths))
                raise ConfigError(
                    f"params[{i}]: sets {', '.join(map(named, diff))} where params[0] does not, or the reverse: "
                    "every set must set the same fields"
                )
        return paths, sets
    raise ConfigError(
        f"params = {quote(params)}: must be a mapping of field path → array, a Table, a DataFrame or a list of mappings"
    )


def _path(p: Any) -> None:
    if not isinstance(p, str):
        raise ConfigError(f"params: key {quote(p)}: a field path must be a string such as 'controller.position.alpha'")


def _check_paths(base: Scenario, paths: Sequence[str], first: Mapping[str, Any]) -> None:
    """Every path names a field of `base` (after the first set's kind changes,
    whose tables the other paths may refer to), else a :class:`ConfigError` with
    the closest valid key."""
    kinds = {p: first[p] for p in paths if p.endswith(".kind")}
    try:
        probe = base.replace(kinds) if kinds else base
    except ConfigError as e:
        raise ConfigError(f"params[0]: {e}") from None
    for p in paths:
        _checked_nominal(probe, p, f"params.{named(p)}")
        refuse_seed(p, f"params.{named(p)}")


def refuse_seed(path: str, where: str) -> None:
    """A parameter set cannot set ``simulation.seed``: the batch gives sample
    ``j`` of every set the seed of run ``j`` (docs/semantics.md §22), so a set's
    own seed would be overwritten and the sets would be run alike."""
    if path == "simulation.seed":
        raise ConfigError(
            f"{where}: a parameter set cannot set the runs' seed; sample j of every set runs with the "
            "seed of run j of the batch, so all sets see the same draws (change seed=, or vary "
            "simulation.seed over the samples)"
        )


# --- the expression language of objectives and constraints --------------------------------
#: Aggregates over the samples of a set; ``pNN`` (``p95``, ``p99_9``) are percentiles.
AGGREGATES = ("mean", "median", "max", "min", "std")
#: Element-wise functions allowed inside an aggregate.
FUNCTIONS = ("abs",)
#: Names of a whole set, used outside aggregates: the fraction of its runs that did
#: not finish ``ok``, and of those that diverged.
RATES = ("failure_rate", "divergence_rate")
#: Values per run computed from the recorded signals, not metrics of the core:
#: ``saturation_time`` (see :func:`saturation_time`) needs ``rotor_speed`` recorded.
DERIVED = {"saturation_time": ("rotor_speed",)}
#: How close to a rotor speed limit counts as at it (relative to ``omega_max``): a
#: clamped, lag-free rotor is at its limit exactly, a lagging one approaches it.
SATURATION_BAND = 1e-6
#: The longest expression read.
MAX_EXPRESSION = 10_000
_PERCENTILE = re.compile(r"p(\d{1,3})(?:_(\d+))?")
_COMPARE = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">="}


def _percentile(name: str) -> float | None:
    m = _PERCENTILE.fullmatch(name)
    if m is None:
        return None
    q = float(m.group(1) + ("." + m.group(2) if m.group(2) else ""))
    return q if q <= 100 else None


def aggregate(name: str, x: np.ndarray) -> float:
    """Aggregate `name` (``mean``, ``median``, ``max``, ``min``, ``std`` with
    ddof = 1 (0 for one value), or a percentile ``p95``) of the values `x`; NaN
    for none. A NaN among them makes it NaN."""
    x = np.asarray(x, dtype=np.float64)
    if x.size == 0:
        return float("nan")
    if name == "std":
        return float(x.std(ddof=1)) if x.size > 1 else 0.0
    if name in ("mean", "median", "max", "min"):
        return float(getattr(np, name)(x))
    q = _percentile(name)
    if q is None:
        raise ConfigError(f"{quote(name)} is not an aggregate (use {', '.join(AGGREGATES)} or a percentile like p95)")
    return float(np.percentile(x, q))


class Expression:
    """A parsed objective or constraint over the runs of one parameter set, e.g.
    ``mean(IAE.x + IAE.y + IAE.z) + 0.01 * p95(effort.Uz)`` or
    ``p95(settling_time.z) <= 4``.

    The language: numbers, ``+ - * / **``, unary ``-``, parentheses; aggregates
    over the set's finished runs (:data:`AGGREGATES`, percentiles ``pNN``) of
    element-wise expressions of metric columns (``IAE.x``, ``effort.Uz``, …) and
    ``abs``; the set's :data:`RATES`; and, in a constraint, one comparison
    (``<``, ``<=``, ``>``, ``>=``). It is read with :mod:`ast` and a whitelist of
    node types, never evaluated as Python.

    Parameters
    ----------
    text : str
        The expression.
    what : str
        Its name in messages (``"objective"``, ``"constraint"``).
    compare : bool
        Whether it is a constraint (one comparison at the top), else a value.

    Raises
    ------
    ConfigError
        Naming the bad token and, for a misspelt name, the closest valid one.
    """

    def __init__(self, text: str, what: str = "objective", compare: bool = False):
        if not isinstance(text, str):
            raise ConfigError(f"{what} = {quote(text)}: must be a string such as 'mean(IAE.x + IAE.y + IAE.z)'")
        if len(text) > MAX_EXPRESSION:
            raise ConfigError(f"{what} = {quote(text)}: longer than {MAX_EXPRESSION} characters")
        self.text = text
        self.what = what
        self.columns: set[str] = set()
        self.op: str | None = None
        try:
            tree = ast.parse(text.strip(), mode="eval").body
        except SyntaxError as e:
            col = f" at column {e.offset}" if e.offset else ""
            raise ConfigError(f"{what} = {quote(text)}: not an expression ({e.msg}{col})") from None
        except (ValueError, RecursionError, MemoryError):
            raise ConfigError(f"{what} = {quote(text)}: not an expression (nested too deeply)") from None
        try:
            if compare:
                if not (isinstance(tree, ast.Compare) and len(tree.ops) == 1 and type(tree.ops[0]) in _COMPARE):
                    raise self._bad(tree, "a constraint is one comparison, e.g. 'p95(settling_time.z) <= 4'")
                self.op = _COMPARE[type(tree.ops[0])]
                self._left = self._scalar(tree.left)
                self._right = self._scalar(tree.comparators[0])
            else:
                self._left = self._scalar(tree)
        except RecursionError:
            raise ConfigError(f"{what} = {quote(text)}: nested too deeply") from None

    # --- parsing: each node becomes a function of the set's columns ---------------------
    def _bad(self, node: ast.AST, why: str) -> ConfigError:
        token = ast.get_source_segment(self.text.strip(), node) or type(node).__name__
        return ConfigError(f"{self.what} = {quote(self.text)}: {quote(token)}: {why}")

    def _name(self, node: ast.AST) -> str | None:
        """``IAE.x`` (an attribute of a name) or ``failure_rate`` as text, else None."""
        if isinstance(node, ast.Name):
            return node.id
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            return f"{node.value.id}.{node.attr}"
        return None

    def _unknown(self, node: ast.AST, name: str, valid: Sequence[str]) -> ConfigError:
        hint = did_you_mean(name, valid)
        return self._bad(node, f"unknown name{hint} (metric columns such as IAE.x, effort.Uz; {', '.join(RATES)})")

    def _arith(self, node: ast.AST, inner: Any) -> Any:
        """Numbers and arithmetic, with `inner` for what else may appear."""
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            x = float(node.value)
            return lambda env: x
        if isinstance(node, ast.BinOp):
            ops = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide, ast.Pow: np.power}
            op = ops.get(type(node.op))
            if op is None:
                raise self._bad(node, "only + - * / ** are allowed")
            a, b = inner(node.left), inner(node.right)
            return lambda env: op(a(env), b(env))
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                a = inner(node.operand)
                return lambda env: np.negative(a(env))
            if isinstance(node.op, ast.UAdd):
                return inner(node.operand)
            raise self._bad(node, "only unary - is allowed")
        return None

    def _scalar(self, node: ast.AST) -> Any:
        """An expression of the set: numbers, rates, aggregates."""
        f = self._arith(node, self._scalar)
        if f is not None:
            return f
        name = self._name(node)
        if name in RATES:
            return lambda env: env[name]
        if name in METRIC_COLUMNS or name in DERIVED:
            raise self._bad(node, f"a metric column is a value per run: aggregate it, e.g. mean({name})")
        if isinstance(node, ast.Call):
            fname = self._name(node.func) if isinstance(node.func, ast.Name) else None
            if fname is None or not (fname in AGGREGATES or _percentile(fname) is not None):
                valid = [*AGGREGATES, "p95", *FUNCTIONS]
                if fname in FUNCTIONS:
                    raise self._bad(
                        node,
                        f"{fname} works on the runs' values: put it inside an aggregate, e.g. mean({fname}(final_error.x))",
                    )
                raise self._unknown_call(node, fname, valid)
            if len(node.args) != 1 or node.keywords:
                raise self._bad(node, f"{fname}() takes one argument")
            arg = self._runs(node.args[0])
            return lambda env: aggregate(fname, arg(env))
        if name is not None:
            raise self._unknown(node, name, [*METRIC_COLUMNS, *DERIVED, *RATES])
        raise self._bad(node, "not allowed (numbers, + - * / **, aggregates such as mean(IAE.x), rates)")

    def _unknown_call(self, node: ast.AST, fname: str | None, valid: Sequence[str]) -> ConfigError:
        if fname is None:
            return self._bad(node, f"not an aggregate (use {', '.join(AGGREGATES)} or a percentile like p95)")
        hint = did_you_mean(fname, valid)
        return self._bad(node, f"unknown aggregate{hint} (use {', '.join(AGGREGATES)} or a percentile like p95)")

    def _runs(self, node: ast.AST) -> Any:
        """An element-wise expression over the set's runs: metric columns, abs, arithmetic."""
        f = self._arith(node, self._runs)
        if f is not None:
            return f
        name = self._name(node)
        if name in METRIC_COLUMNS or name in DERIVED:
            self.columns.add(name)
            return lambda env: env["columns"][name]
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
            if len(node.args) != 1 or node.keywords:
                raise self._bad(node, f"{node.func.id}() takes one argument")
            arg = self._runs(node.args[0])
            return lambda env: np.abs(arg(env))
        if isinstance(node, ast.Call):
            raise self._bad(node, "aggregates do not nest; inside one, use metric columns, numbers, + - * / ** and abs")
        if name in RATES:
            raise self._bad(node, f"{name} is a number of the whole set: use it outside the aggregate")
        if name is not None:
            raise self._unknown(node, name, [*METRIC_COLUMNS, *DERIVED, *RATES])
        raise self._bad(node, "not allowed inside an aggregate (metric columns, numbers, + - * / **, abs)")

    @property
    def signals(self) -> list[str]:
        """The recorded signals its derived columns need (none for metrics only)."""
        return sorted({s for c in self.columns if c in DERIVED for s in DERIVED[c]})

    # --- evaluation ---------------------------------------------------------------------
    def _env(self, result: MonteCarloResult) -> dict[str, Any]:
        ok = result.ok
        status = result.table["status"]
        columns = {
            # a set without a finished run (an invalid scenario) keeps no signals: nothing to derive
            c: (saturation_time(result) if c in DERIVED and ok.any() else result.table.get(c, np.zeros(len(ok))))[ok]
            for c in self.columns
        }
        return {
            "columns": columns,
            "failure_rate": result.failure_rate,
            "divergence_rate": float(np.mean(status == DIVERGED)) if len(status) else float("nan"),
        }

    def value(self, result: MonteCarloResult) -> float:
        """The expression's value on one set's runs (the left side, for a constraint)."""
        with np.errstate(all="ignore"):
            return float(self._left(self._env(result)))

    def sides(self, result: MonteCarloResult) -> tuple[float, float]:
        """A constraint's two sides on one set's runs."""
        env = self._env(result)
        with np.errstate(all="ignore"):
            return float(self._left(env)), float(self._right(env))

    def holds(self, result: MonteCarloResult) -> bool:
        """Whether a constraint holds (False when a side is NaN)."""
        a, b = self.sides(result)
        return bool({"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[self.op or "<="])

    def violation(self, result: MonteCarloResult) -> float:
        """How far a constraint is from holding (0 when it holds, inf for NaN sides)."""
        a, b = self.sides(result)
        if not (math.isfinite(a) and math.isfinite(b)):
            return math.inf
        return max(0.0, a - b) if self.op in ("<", "<=") else max(0.0, b - a)

    def __repr__(self) -> str:
        return f"Expression({self.text!r})"


def saturation_time(result: MonteCarloResult) -> np.ndarray:
    """Per run of a batch kept with ``rotor_speed``, the time (s) during which some
    rotor is at or beyond its speed limits ``actuators.omega_min``/``omega_max``
    (per run when varied), within :data:`SATURATION_BAND` × ``omega_max``: on the
    recorded grid, each row counting until the next (left rectangles). Without
    ``actuators.saturation`` it is the time the rotors would be saturated. NaN for
    a run that did not finish.

    Raises
    ------
    ConfigError
        When the batch did not keep ``rotor_speed`` (``evaluate(..., signals=["rotor_speed"])``).
    """
    traj = result.trajectories
    if traj is None or "rotor_speed" not in traj:
        raise ConfigError(
            "saturation_time needs the runs' rotor speeds: evaluate(..., signals=['rotor_speed']) "
            "(ftsc.tune asks for them when an objective or constraint uses saturation_time)"
        )

    def limit(field: str) -> np.ndarray:
        path = f"actuators.{field}"
        if path in result.table:
            return np.asarray(result.table[path], dtype=float)[:, None, None]
        return np.full((1, 1, 1), float(result.scenario[path]))

    w = np.asarray(traj["rotor_speed"], dtype=float)  # (runs, rows, 4)
    t = np.asarray(traj["t"], dtype=float)
    band = SATURATION_BAND * limit("omega_max")
    at = ((w >= limit("omega_max") - band) | (w <= limit("omega_min") + band)).any(axis=2)
    out = (at[:, :-1] * np.diff(t)[None, :]).sum(axis=1) if w.shape[1] > 1 else np.zeros(len(w))
    out = out.astype(float)
    out[~result.ok] = np.nan
    return out


class EvaluateResult:
    """The outcome of :func:`ftsc.evaluate`: K parameter sets × n samples.

    ``table`` is a dict of numpy arrays with one row per finished run, set by set:
    ``set`` and ``sample`` (the indices), one column per parameter path (the set's
    value), one per varied path (the sample's value, the same for every set),
    ``status``, ``message`` and every metric per channel (``IAE.x`` …), as in
    :class:`ftsc.MonteCarloResult`. A set whose scenario is invalid has its n rows
    marked ``invalid`` (the message says why) and ``scenarios[k] = None``.
    ``partial`` is True when the evaluation was stopped (Ctrl-C) before every
    chunk finished.
    """

    def __init__(
        self,
        scenario: Scenario,
        paths: list[str],
        params: list[dict[str, Any]],
        scenarios: list[Scenario | None],
        results: list[MonteCarloResult],
        vary: list[dict[str, Any]],
        seed: int,
        n: int,
        partial: bool,
    ):
        self.scenario = scenario
        self.paths = paths
        self.params = params
        self.scenarios = scenarios
        self.vary = vary
        self.seed = int(seed)
        self.n = int(n)
        self.partial = bool(partial)
        self._results = results
        self.table = self._table()

    def _table(self) -> dict[str, np.ndarray]:
        parts = [r.table for r in self._results]
        sizes = [len(r) for r in self._results]
        out: dict[str, np.ndarray] = {
            _SET: np.repeat(np.arange(len(parts), dtype=np.int64), sizes),
            _SAMPLE: np.concatenate([t["run"] for t in parts]).astype(np.int64),
        }
        for p in self.paths:
            values = [s[p] for s in self.params]
            numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
            column = np.array(values, dtype=np.float64 if numeric else str)
            out[p] = np.repeat(column, sizes)
        for c in [v["path"] for v in self.vary] + ["status", "message", *METRIC_COLUMNS]:
            out[c] = np.concatenate([t[c] for t in parts])
        return out

    # --- access -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.table[_SET])

    def __getitem__(self, column: str) -> np.ndarray:
        return self.table[column]

    @property
    def sets(self) -> int:
        """How many parameter sets (K)."""
        return len(self.params)

    @property
    def ok(self) -> np.ndarray:
        """Per row, whether the run finished (status ``"ok"``)."""
        return self.table["status"] == schema.OK

    @property
    def complete(self) -> np.ndarray:
        """Per set, whether all its n samples ran (False only for a stopped evaluation:
        Ctrl-C, or a chunk of the set that the executor failed to run)."""
        return np.array([len(r) == self.n and not r.partial for r in self._results], dtype=bool)

    @property
    def failure_rates(self) -> np.ndarray:
        """Per set, the fraction of its finished runs that did not finish ``ok`` (NaN if none ran)."""
        return np.array([r.failure_rate for r in self._results])

    def set(self, k: int) -> MonteCarloResult:
        """Set `k`'s runs as a :class:`ftsc.MonteCarloResult` of its scenario (``run``
        is the sample index): its ``summary()``, ``report()``, ``failure_rate`` and
        ``scenario_of(j)`` work as for any batch."""
        k = count("set", k, 0, self.sets)
        return self._results[k]

    def values(self, column: str) -> np.ndarray:
        """``(K, n)`` array of one column, set by set (NaN where a run did not finish
        or, in a stopped evaluation, did not run)."""
        if column not in self.table:
            raise KeyError(f"no column {column!r}")
        out = np.full((self.sets, self.n), np.nan)
        for k, r in enumerate(self._results):
            good = r.ok
            out[k, r.table["run"][good]] = r.table[column][good]
        return out

    def scenario_of(self, k: int, j: int) -> Scenario:
        """The scenario of set `k`, sample `j`: ``ftsc.simulate`` of it reproduces row ``(k, j)``.

        Parameters
        ----------
        k : int
            The set, in ``[0, K)``.
        j : int
            The sample: one of ``[0, n)`` (run or not), or any later one of the
            same sampler, as :meth:`MonteCarloResult.scenario_of`.

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            When `k` or `j` is not a whole number in its range, or set `k`'s
            scenario is invalid.
        """
        k, j = count("set", k, 0, self.sets), count("sample", j, 0, N_LIMIT, " (a sample index)")
        if self.scenarios[k] is None:
            raise ConfigError(f"set {k}: its scenario is invalid: {self._results[k].table['message'][0]}")
        return self._results[k].scenario_of(j)

    def summary(self, columns: str | Sequence[str] = ("IAE.x", "IAE.y", "IAE.z"), stat: str = "mean") -> Table:
        """One row per set: its parameters, its failure rate and one statistic of each
        of `columns` over its finished runs.

        Parameters
        ----------
        columns : str or sequence of str
            Metric columns (one name alone is one column).
        stat : str
            ``"mean"``, ``"median"``, ``"std"``, ``"min"``, ``"max"`` or a
            percentile ``"p95"``.
        """
        if not (stat in AGGREGATES or (stat.startswith("p") and stat[1:].replace(".", "", 1).isdigit())):
            raise ConfigError(f"stat = {quote(stat)}: use one of {', '.join(AGGREGATES)} or a percentile such as 'p95'")
        out: dict[str, Any] = {p: [s[p] for s in self.params] for p in self.paths}
        out["failure_rate"] = self.failure_rates
        # one name alone is one column, not its characters
        for c in [columns] if isinstance(columns, str) else columns:
            if c not in self.table:
                hint = did_you_mean(c, list(self.table))
                raise ConfigError(f"columns: {quote(c)} is not a column of the table{hint}")
            out[f"{stat}({c})"] = [aggregate(stat, r.table[c][r.ok]) for r in self._results]
        return Table(out, index=list(range(self.sets)), index_name="set")

    def score(self, expression: str | Expression) -> np.ndarray:
        """Per set, the value of `expression` over its finished runs
        (``res.score("mean(IAE.x + IAE.y + IAE.z)")``; see :class:`Expression`)."""
        expr = expression if isinstance(expression, Expression) else Expression(expression, "expression")
        return np.array([expr.value(r) for r in self._results])

    def __repr__(self) -> str:
        state = ", partial" if self.partial else ""
        return f"<EvaluateResult {self.scenario.name!r}: {self.sets} sets × {self.n} samples, {len(self)} runs{state}>"

    def to_pandas(self) -> pandas.DataFrame:
        """The table as a DataFrame (``attrs``: scenario name, seed, n, partial). Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("EvaluateResult.to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        df = pd.DataFrame(dict(self.table))
        df.attrs.update(scenario=self.scenario.name, seed=self.seed, n=self.n, partial=self.partial)
        return df


def _invalid(base: Scenario, inputs: _Inputs, message: str) -> MonteCarloResult:
    """The n rows of a set whose scenario is invalid: status ``invalid``, metrics NaN."""
    n = inputs.n
    table: dict[str, np.ndarray] = {"run": np.arange(n, dtype=np.int64)}
    for v in inputs.vary:
        table[v["path"]] = np.full(n, np.nan)
    table["status"] = np.full(n, INVALID)
    table["message"] = np.full(n, message)
    for c in METRIC_COLUMNS:
        table[c] = np.full(n, np.nan)
    return MonteCarloResult(table, base, inputs.vary, inputs.seed, n)


def evaluate(
    scenario: ScenarioLike,
    params: Any,
    vary: Mapping[str, Any] | None = None,
    n: int | None = None,
    seed: int | None = None,
    threads: int | None = None,
    executor: cf.Executor | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
    signals: Sequence[str] | None = None,
    record_every: int = 1,
    max_memory: int = 2 << 30,
) -> EvaluateResult:
    """Runs K parameter sets of `scenario`, each over the same `n` Monte Carlo samples.

    Parameters
    ----------
    scenario : str, path, Scenario or dict
        Anything :func:`ftsc.simulate` takes; its ``[montecarlo]`` table gives the
        defaults of `n`, `seed` and `vary`.
    params : mapping, Table, DataFrame or sequence of mappings
        The parameter sets (see :func:`parameter_sets`): field path → array of K
        values, ``{"controller.position.alpha": [1.5, 2.0], "controller.position.tau": [0.2, 0.3]}``.
        A new ``controller.kind`` replaces the controller table before the set's
        other fields are applied (docs/semantics.md §24).
    vary : mapping, optional
        Field path → distribution, as for :func:`ftsc.monte_carlo`; no path may
        be both set and varied.
    n : int, optional
        Samples per set (default: the table's, else 1).
    seed : int, optional
        The batch seed (default: the table's, else 0). Sample ``j`` is run ``j``
        of a batch with this seed, for every set.
    threads : int, optional
        Locally, the worker threads (default: all cores); with an `executor`, the
        Rust threads of each task (default 1).
    executor : concurrent.futures.Executor, optional
        Where the chunks run (a Dask ``client.get_executor()``, a
        ``ProcessPoolExecutor``); results are identical in every case.
    chunk_size : int, optional
        Samples per chunk (a chunk never spans two sets).
    progress : bool
        Show a progress bar (only on a terminal or in a notebook).
    signals : sequence of str, optional
        Signals of :data:`ftsc.SIGNALS` to keep per run (``set(k).trajectories``),
        e.g. ``["rotor_speed"]`` for ``saturation_time``; default: metrics only.
        Each set keeps them on its own grid, so `params` may set
        ``simulation.duration``, ``simulation.dt`` or ``simulation.record_every``,
        but `vary` may not vary them.
    record_every : int
        Decimation of the kept signals.
    max_memory : int
        Bytes the K × n run table, the kept signals and the chunks in flight may
        take, checked first.

    Returns
    -------
    EvaluateResult
        K × n rows with ``set`` and ``sample`` indices; row ``(k, j)`` is
        bit-identical to ``ftsc.simulate(result.scenario_of(k, j))``. A set whose
        scenario is invalid (a gain out of its range) has its rows marked
        ``invalid``; a diverging run is marked ``diverged``, and the others go on.
        Ctrl-C stops after the chunks that finished (``partial = True``; see
        :attr:`EvaluateResult.complete`); so does a chunk the executor fails to
        run, whose runs are then marked ``failed`` (message ``executor failed:
        <the error>``) with a ``RuntimeWarning``, as in :func:`ftsc.monte_carlo`.

    Raises
    ------
    ConfigError
        For params that are not parameter sets, an unknown field path, a path
        both set and varied, a set that sets ``simulation.seed``, a bad `vary`, `n`, `seed`, `threads` or `chunk_size`,
        a varied grid field with `signals` kept, an `executor` that is no
        ``concurrent.futures.Executor``, or an evaluation that would not fit in
        `max_memory`.
    """
    _check_executor(executor)
    local = executor is None
    base = as_scenario(scenario)
    paths, sets = parameter_sets(params)
    _check_paths(base, paths, sets[0])
    table = base.montecarlo
    n_samples = count("n", table.get("n", 1) if n is None else n, 0, N_LIMIT, " (samples per parameter set)")
    inputs = _resolve_inputs(base, n_samples, seed, vary, threads, local)
    both = [p for p in (v["path"] for v in inputs.vary) if p in paths]
    if both:
        raise ConfigError(
            f"vary.{named(both[0])}: also set by params; a field is either set per parameter set or varied "
            "over the samples, not both (remove it from one of the two)"
        )
    scenarios: list[Scenario | None] = []
    errors: list[str] = []
    for k, values in enumerate(sets):
        try:
            scenarios.append(base.replace(values))
            errors.append("")
        except ConfigError as e:
            scenarios.append(None)
            errors.append(f"set {k}: {e}")
        # a whole [simulation] table may set the seed too, past the paths' check
        changed = scenarios[-1]
        if changed is not None and changed["simulation.seed"] != base["simulation.seed"]:
            refuse_seed("simulation.seed", f"params[{k}]")
    workers = _executor_workers(executor) if executor is not None else (inputs.threads or os.cpu_count() or 1)
    # a set may set the grid (simulation.duration, say), so each keeps its own rows; the
    # memory check counts every set at the longest grid, a bound for them all
    valid = [sc for sc in scenarios if sc is not None]
    widest = max(valid, key=lambda sc: _core.record_rows(sc.to_json()), default=base) if signals is not None else base
    total = _Inputs(widest, len(sets) * inputs.n, inputs.seed, inputs.vary, inputs.vary_json, inputs.threads)
    plan = _plan(total, signals is None, record_every, signals, None, local, workers, max_memory, "signals=None")
    size = plan.chunk_size if chunk_size is None else count("chunk_size", chunk_size, 1)
    size = max(1, min(size, inputs.n))

    per_inputs = [
        _Inputs(sc, inputs.n, inputs.seed, inputs.vary, inputs.vary_json, inputs.threads) if sc is not None else inputs
        for sc in scenarios
    ]
    collectors = [
        _Collector(
            i, dataclasses.replace(plan, chunk_size=size, rows=_kept_rows(i.scenario, plan.every) if plan.keep else 0)
        )
        for i in per_inputs
    ]
    per_chunk = 1 if local else inputs.threads
    jsons = [sc.to_json() if sc is not None else "" for sc in scenarios]
    tasks = (
        (jsons[k], inputs.vary_json, inputs.seed, a, min(a + size, inputs.n), per_chunk, plan.every, k)
        for k in range(len(sets))
        if scenarios[k] is not None
        for a in range(0, inputs.n, size)
    )
    runs = sum(inputs.n for sc in scenarios if sc is not None)
    bar = _progress(runs, progress, desc="evaluate")

    def collect(out: dict[str, Any]) -> None:
        collectors[out["set"]].add(out)

    def fail(args: tuple[Any, ...], message: str) -> None:
        collectors[args[7]].fail(args[3], args[4], message)

    try:
        with _local_executor(workers) if executor is None else contextlib.nullcontext(executor) as ex:
            partial = _run_chunks(ex, tasks, plan.in_flight, collect, bar, fn=run_set_chunk, fail=fail)
    finally:
        if bar is not None:
            bar.close()
    results = []
    for k, sc in enumerate(scenarios):
        if sc is None:
            results.append(_invalid(base, inputs, errors[k]))
        else:
            done = sum(c - s for s, c in collectors[k].ranges.items())
            # runs the executor failed to run are rows, but the set did not run them all
            results.append(collectors[k].result(per_inputs[k], done < inputs.n or collectors[k].failed > 0))
    return EvaluateResult(base, paths, sets, scenarios, results, inputs.vary, inputs.seed, inputs.n, partial)
