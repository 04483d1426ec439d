"""``ftsc.tune``: gain tuning on batches with Optuna — a search space by field
path, an objective over the metrics of n Monte Carlo samples (the same samples
for every trial), constraints, resumable studies.

Each round asks the sampler for B trials (Optuna's ask/tell), runs the B × n
runs in one :func:`ftsc.evaluate` call, so both cores stay busy, and tells the
sampler the B values. A trial whose runs fail more often than allowed, that
breaks a constraint or whose objective is not finite is *infeasible*: it never
becomes the best, and it is told to the sampler as :data:`PENALTY` × (1 +
its violation), above every feasible value, so that the sampler (CMA-ES and TPE
rank the values) learns to leave the infeasible region — a failed trial would
teach it nothing. Its reason is in its ``ftsc`` user attribute (:data:`ATTRS`). The study runs in
memory; with an Optuna storage URL (``sqlite:///tune.db``) each batch's trials are
written to it once told, so an interrupted study resumes where it stopped, and
Ctrl-C keeps the finished trials.

Optuna is imported only when a study runs (``pip install 'ftsc[tune]'``).
"""

from __future__ import annotations

import ast
import concurrent.futures as cf
import contextlib
import functools
import math
import re
import sys
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import numpy as np

from .distributions import _checked_nominal, _nominal, parse
from .errors import ConfigError, quote
from .errors import name as named
from .evaluate import EvaluateResult, Expression, evaluate, refuse_seed
from .montecarlo import _progress
from .montecarlo_result import MonteCarloResult
from .scenario import N_LIMIT, SEED_LIMIT, Scenario, ScenarioLike, as_scenario, count
from .table import Table

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    from matplotlib.figure import Figure

__all__ = ["SAMPLERS", "Param", "TuneResult", "categorical", "integer", "odd_pair", "parse_space", "real", "tune"]

#: The samplers by name.
SAMPLERS = ("cmaes", "tpe", "random")
#: The largest p of :func:`odd_pair`.
MAX_ODD = 99
#: The user attribute of a trial that holds what ftsc knows of it, one dict (one
#: write to a storage): ``objective``, ``feasible``, ``failure_rate``,
#: ``constraints`` (each one's left side), ``reason`` (why it is infeasible or was
#: interrupted), ``broken`` (each broken constraint's two sides), ``failures``
#: (the other reasons, by kind) and ``baseline`` (the scenario's own values).
ATTRS = "ftsc"
#: What an infeasible trial is told, times (1 + its violation): above any objective a study should have.
PENALTY = 1e9
# the largest violation told (so that the value stays finite)
_MAX_VIOLATION = 1e6
_INTERRUPTED = "interrupted"


def _optuna() -> Any:
    """Optuna, imported at the first call.

    Returns
    -------
    module
        ``optuna``.

    Raises
    ------
    ImportError
        Without Optuna, saying what to install.
    """
    try:
        if "optuna" in sys.modules:
            import optuna
        else:
            from tqdm.std import TqdmWarning

            # Optuna imports tqdm.auto, which in a notebook without ipywidgets warns
            # "IProgress not found" although ftsc shows no widget (montecarlo._progress
            # draws the text bar there); that warning alone, at that import alone
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="IProgress not found", category=TqdmWarning)
                import optuna
    except ImportError as e:
        raise ImportError("ftsc.tune needs Optuna: pip install 'ftsc[tune]'") from e
    return optuna


# --- the search space -----------------------------------------------------------------------
@dataclass(frozen=True)
class Param:
    """One dimension of a search space; build one with :func:`real`,
    :func:`integer`, :func:`categorical` or :func:`odd_pair` (or write its string
    form: ``"0.5:5"``, ``"0.01:10:log"``, ``"1:9:int"``, ``"choice(5, 7, 9)"``,
    ``"odd_pair(15)"``). ``str()`` gives the string form."""

    kind: str
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: tuple[Any, ...] = ()

    def __str__(self) -> str:
        if self.kind == "choice":
            return f"choice({', '.join(map(repr, self.choices))})"
        if self.kind == "odd_pair":
            return f"odd_pair({int(self.low)}, {int(self.high)})"
        fmt = (lambda x: str(int(x))) if self.kind == "int" else repr
        return (
            f"{fmt(self.low)}:{fmt(self.high)}" + (":int" if self.kind == "int" else "") + (":log" if self.log else "")
        )

    def pairs(self) -> list[tuple[int, int]]:
        """For :func:`odd_pair`: one ``(p, r)`` of odd ``low <= r < p <= high`` per
        distinct ratio r/p, the one of smallest p, by increasing r/p, so
        neighbouring indices are neighbouring powers.

        Returns
        -------
        list of (int, int)
            With ``low = 1`` each ratio in lowest terms; above, a ratio whose
            lowest terms have ``r < low`` (1/3 with ``low = 3``) as its smallest
            multiple in the space (9/3).
        """
        return list(_odd_pairs(int(self.low), int(self.high)))

    def distribution(self) -> Any:
        """The Optuna distribution (an index into :meth:`pairs` for an odd pair)."""
        d = _optuna().distributions
        if self.kind == "real":
            return d.FloatDistribution(self.low, self.high, log=self.log)
        if self.kind == "int":
            return d.IntDistribution(int(self.low), int(self.high), log=self.log)
        if self.kind == "choice":
            return d.CategoricalDistribution(list(self.choices))
        return d.IntDistribution(0, len(self.pairs()) - 1)

    def decode(self, key: str, value: Any) -> dict[str, Any]:
        """The fields set by a trial's `value`."""
        if self.kind == "odd_pair":
            first, second = _pair_paths(key)
            p, r = self.pairs()[int(value)]
            return {first: p, second: r}
        if self.kind == "int":
            return {key: int(value)}
        if self.kind == "real":
            return {key: float(value)}
        return {key: value}

    def encode(self, key: str, scenario: Scenario) -> Any:
        """The trial value of `scenario`'s own setting, or None if it is outside the space."""
        if self.kind == "odd_pair":
            first, second = _pair_paths(key)
            p, r = scenario[first], scenario[second]
            for i, (pp, rr) in enumerate(self.pairs()):
                if rr * p == pp * r:  # the same ratio: the same law
                    return i
            return None
        value = _nominal(scenario, key)
        if self.kind == "choice":
            return value if value in self.choices else None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not self.low <= value <= self.high:
            return None
        return int(value) if self.kind == "int" else float(value)


@functools.lru_cache(maxsize=64)
def _odd_pairs(low: int, high: int) -> tuple[tuple[int, int], ...]:
    # cached: every trial decoded, every row of a trials table or a plot asks for
    # them, and odd_pair(99) has some 2 500 pairs to sort
    seen: dict[Fraction, tuple[int, int]] = {}
    for p in range(low + 2, high + 1, 2):  # increasing p: the first pair of a ratio is its smallest
        for r in range(low, p, 2):
            seen.setdefault(Fraction(r, p), (p, r))
    return tuple(seen[q] for q in sorted(seen))


def real(low: float, high: float, log: bool = False) -> Param:
    """A real parameter in ``[low, high]``, uniform or (``log``) log-uniform."""
    return _checked_range("real", low, high, log)


def integer(low: int, high: int, log: bool = False) -> Param:
    """An integer parameter in ``[low, high]``."""
    return _checked_range("int", low, high, log)


def categorical(values: Sequence[Any]) -> Param:
    """One of `values` (numbers, strings or booleans)."""
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Sequence) or not values:
        raise ConfigError(f"choice({quote(values)}): give a list of one or more values, e.g. choice(5, 7, 9)")
    for v in values:
        if not isinstance(v, (str, bool, int, float)) or (isinstance(v, float) and not math.isfinite(v)):
            raise ConfigError(f"choice: {quote(v)} is not a finite number, a string or a boolean")
    if len(set(map(repr, values))) != len(values):
        raise ConfigError(f"choice({quote(list(values))}): a value is repeated")
    return Param("choice", choices=tuple(values))


def odd_pair(high: int = 15, low: int = 1) -> Param:
    """The pair ``(p, r)`` of FTSC's fractional power ``r/p`` (docs/semantics.md §5):
    odd integers with ``low <= r < p <= high``, one per distinct ratio
    (:meth:`Param.pairs`). Its key in a space is the two paths joined by ``/``:
    ``"controller.position.p/r"``. `high` comes first, as in ``"odd_pair(15)"``;
    the string ``"odd_pair(3, 15)"`` is ``odd_pair(15, 3)``."""
    for what, v in (("low", low), ("high", high)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1 or v % 2 == 0 or v > MAX_ODD:
            raise ConfigError(f"odd_pair({what} = {quote(v)}): must be an odd integer in [1, {MAX_ODD}]")
    if not low < high:
        raise ConfigError(f"odd_pair(low = {low}, high = {high}): needs low < high (p > r >= low)")
    return Param("odd_pair", float(low), float(high))


def _checked_range(kind: str, low: Any, high: Any, log: Any) -> Param:
    form = f"{quote(low)}:{quote(high)}"
    for v in (low, high):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
            raise ConfigError(f"{form}: the bounds must be finite numbers")
        if kind == "int" and float(v) != int(v):
            raise ConfigError(f"{form}:int: the bounds of an integer parameter must be integers")
    if not isinstance(log, bool):
        raise ConfigError(f"log = {quote(log)}: must be true or false")
    if not low < high:
        raise ConfigError(f"{form}: needs low < high")
    if log and low <= 0:
        raise ConfigError(f"{form}:log: a log scale needs low > 0")
    return Param(kind, float(low), float(high), log)


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(rf"\s*({_NUMBER})\s*:\s*({_NUMBER})\s*((?::\s*(?:log|int)\s*)*)")


def param(key: str, spec: Any) -> Param:
    """A :class:`Param` from any of its forms: a Param, a ``(low, high)`` tuple (a
    real), or a string ``"LO:HI"``, ``"LO:HI:log"``, ``"LO:HI:int"``,
    ``"LO:HI:int:log"``, ``"choice(a, b, …)"``, ``"odd_pair(HIGH)"`` or
    ``"odd_pair(LOW, HIGH)"``; errors name `key`."""
    where = f"space.{named(key)}"
    try:
        if isinstance(spec, Param):
            return spec
        if isinstance(spec, tuple) and len(spec) == 2:
            return real(*spec)
        if not isinstance(spec, str):
            raise ConfigError(f"{quote(spec)}: write LO:HI, LO:HI:log, LO:HI:int, choice(a, b, …) or odd_pair(HIGH)")
        m = _RANGE.fullmatch(spec)
        if m:
            flags = [f.strip() for f in m.group(3).split(":") if f.strip()]
            kind = "int" if "int" in flags else "real"
            low, high = (float(m.group(1)), float(m.group(2)))
            if kind == "int" and low == int(low) and high == int(high):
                low, high = int(low), int(high)
            return _checked_range(kind, low, high, "log" in flags)
        call = ast.parse(spec.strip(), mode="eval").body
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and not call.keywords):
            raise ValueError
        args = [ast.literal_eval(a) for a in call.args]
        if call.func.id == "choice":
            return categorical(args[0] if len(args) == 1 and isinstance(args[0], list) else args)
        if call.func.id == "odd_pair" and len(args) in (1, 2):
            return odd_pair(args[-1], args[0] if len(args) == 2 else 1)
        raise ValueError
    except ConfigError as e:
        raise ConfigError(f"{where}: {e}") from None
    except (ValueError, SyntaxError, TypeError, RecursionError, MemoryError):
        raise ConfigError(
            f"{where} = {quote(spec)}: not a parameter; write LO:HI, LO:HI:log, LO:HI:int, choice(a, b, …) "
            "or odd_pair(HIGH) (for a key 'PATH/OTHER' such as controller.position.p/r)"
        ) from None


def _pair_paths(key: str) -> tuple[str, str]:
    head, _, other = key.rpartition("/")
    parent = head.rpartition(".")[0]
    return head, f"{parent}.{other}" if parent else other


def parse_space(scenario: Scenario, space: Mapping[str, Any]) -> dict[str, Param]:
    """The search space `space` (key → parameter in any form :func:`param` takes),
    checked against `scenario`: each key a numeric field (or, for
    :func:`categorical`, any field), an odd pair's key two integer fields
    ``PATH/OTHER``.

    Raises
    ------
    ConfigError
        For an empty space, an unknown or non-numeric field (with the closest
        valid key), a field given twice, or a parameter that does not parse.
    """
    if not isinstance(space, Mapping) or not space:
        raise ConfigError(
            f"space = {quote(space)}: give a mapping of field path → range, e.g. {{'controller.position.alpha': '0.5:5'}}"
        )
    out: dict[str, Param] = {}
    fields: dict[str, str] = {}
    for key, spec in space.items():
        if not isinstance(key, str):
            raise ConfigError(f"space: key {quote(key)}: a field path must be a string")
        p = param(key, spec)
        if (p.kind == "odd_pair") != ("/" in key):
            why = (
                "an odd_pair needs a key PATH/OTHER such as controller.position.p/r"
                if p.kind == "odd_pair"
                else "'/' joins the two paths of an odd_pair only"
            )
            raise ConfigError(f"space.{named(key)}: {why}")
        paths = list(_pair_paths(key)) if p.kind == "odd_pair" else [key]
        for path in paths:
            _check_field(scenario, path, key, numeric=p.kind != "choice", odd=p.kind == "odd_pair")
            if path in fields:
                raise ConfigError(f"space.{named(key)}: {named(path)} is already tuned by space.{named(fields[path])}")
            fields[path] = key
        out[key] = p
    return out


def _check_field(scenario: Scenario, path: str, key: str, numeric: bool, odd: bool = False) -> None:
    where = f"space.{named(key)}"
    nominal = _checked_nominal(scenario, path, where, f"{named(path)}: no such field")
    refuse_seed(path, where)
    if numeric and (isinstance(nominal, bool) or not isinstance(nominal, (int, float))):
        raise ConfigError(
            f"{where}: {named(path)} = {quote(nominal)} is not a number; tune numeric fields (or use choice)"
        )
    # an odd pair sets two odd integers: alpha/beta would be tuned on a grid of them
    if odd and not (float(nominal).is_integer() and int(nominal) % 2 == 1):
        raise ConfigError(
            f"{where}: {named(path)} = {quote(nominal)} is not an odd integer; odd_pair tunes the odd p and r "
            "of an FTSC power (controller.position.p/r, controller.attitude.p/r)"
        )


def _plain_log_labels(axis: Any) -> None:
    """A log axis labelled in plain numbers (0.2, 1, 10), and over less than about
    a decade and a half also at 2 and 5 of each decade: matplotlib's default
    labels every minor tick of a short axis as 2×10⁻¹, 3×10⁻¹, …, which run into
    each other."""
    from matplotlib.ticker import FuncFormatter

    def minor(v: float, _: Any) -> str:
        lo, hi = axis.get_view_interval()
        lead = round(v / 10 ** math.floor(math.log10(v))) if v > 0 else 0
        return f"{v:g}" if 0 < lo < hi <= 30 * lo and lead in (2, 5) else ""

    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(FuncFormatter(minor))


# --- the result -----------------------------------------------------------------------------
class TuneResult:
    """The outcome of :func:`ftsc.tune`.

    Attributes
    ----------
    study : optuna.Study
        The study, with every trial (also those of earlier sessions of a resumed one).
    scenario : Scenario
        The tuned scenario as given (its own values are the baseline trial's).
    space : dict of str to Param
        The search space.
    best_params : dict or None
        Field path → value of the best feasible trial (both paths of an odd pair).
    best_value : float
        Its objective (NaN if no trial was feasible).
    baseline_value : float
        The objective of the scenario's own values, if they were in the space and
        evaluated (the first trial; in a study whose first batch was interrupted,
        the one a resumed session ran anew), else NaN.
    interrupted : bool
        Whether the study was stopped (Ctrl-C) before its trials were done.
    seconds, batch_seconds : float
        Wall time of this session, and the part spent in :func:`ftsc.evaluate`.
    runs : int
        Runs simulated in this session.
    """

    def __init__(
        self,
        study: Any,
        scenario: Scenario,
        space: dict[str, Param],
        meta: dict[str, Any],
        interrupted: bool,
        seconds: float,
        batch_seconds: float,
        runs: int,
    ):
        self.study = study
        self.scenario = scenario
        self.space = space
        self.meta = meta
        self.interrupted = interrupted
        self.seconds = seconds
        self.batch_seconds = batch_seconds
        self.runs = runs

    def _params(self, trial: Any) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, p in self.space.items():
            if key in trial.params:
                out.update(p.decode(key, trial.params[key]))
        return out

    def _complete(self) -> list[Any]:
        """The feasible trials."""
        optuna = _optuna()
        complete = optuna.trial.TrialState.COMPLETE
        return [t for t in self.study.trials if t.state == complete and _info(t).get("feasible", True)]

    @property
    def best_trial(self) -> Any:
        """The best feasible trial (an ``optuna.trial.FrozenTrial``), or None."""
        done = self._complete()
        return min(done, key=lambda t: (t.value, t.number)) if done else None

    @property
    def best_params(self) -> dict[str, Any] | None:
        best = self.best_trial
        return self._params(best) if best is not None else None

    @property
    def best_value(self) -> float:
        best = self.best_trial
        return float(best.value) if best is not None else float("nan")

    @property
    def baseline_value(self) -> float:
        complete = _optuna().trial.TrialState.COMPLETE
        for t in self.study.trials:
            # a baseline trial stopped by Ctrl-C has no objective; the one run anew does
            if t.state == complete and _info(t).get("baseline"):
                return float(_info(t).get("objective", float("nan")))
        return float("nan")

    @property
    def baseline_feasible(self) -> bool:
        """Whether the baseline trial (the scenario's own values) is feasible."""
        return any(_info(t).get("baseline") for t in self._complete())

    @property
    def best_scenario(self) -> Scenario | None:
        """The scenario with the best trial's values, carrying the study's batch as
        its ``[montecarlo]`` table (``n``, ``seed``, ``vary``), so
        ``ftsc montecarlo best.toml`` re-runs it; ``.to_toml(path)`` writes it."""
        params = self.best_params
        if params is None:
            return None
        sc = self.scenario.replace(params)
        data = sc.to_dict()
        data["montecarlo"] = {"n": self.meta["n"], "seed": self.meta["seed"], "vary": dict(self.meta["vary"])}
        return Scenario(data)

    @property
    def trials(self) -> Table:
        """One row per trial (index ``trial``): ``state`` (Optuna's), ``feasible``,
        ``value`` (the objective, also of an infeasible trial; NaN if not
        computed), the fields set (both of an odd pair), ``failure_rate``, one
        column per constraint (its left side) and ``reason`` (why a trial is
        infeasible or was interrupted; empty otherwise)."""
        rows = self.study.trials
        fields: list[str] = []
        for key, p in self.space.items():
            fields += list(_pair_paths(key)) if p.kind == "odd_pair" else [key]
        constraints = list(self.meta.get("constraints", []))
        cols: dict[str, list[Any]] = {"state": [], "feasible": [], "value": []}
        cols.update({f: [] for f in fields})
        cols["failure_rate"] = []
        cols.update({c: [] for c in constraints})
        cols["reason"] = []
        for t in rows:
            attrs = _info(t)
            cols["state"].append(t.state.name)
            cols["feasible"].append(t.state.name == "COMPLETE" and bool(attrs.get("feasible", True)))
            cols["value"].append(float(attrs.get("objective", float("nan"))))
            params = self._params(t)
            for f in fields:
                cols[f].append(params.get(f, float("nan")))
            cols["failure_rate"].append(float(attrs.get("failure_rate", float("nan"))))
            for c in constraints:
                cols[c].append(float(attrs.get("constraints", {}).get(c, float("nan"))))
            cols["reason"].append(str(attrs.get("reason", "")))
        for f in fields:  # a choice of strings stays text
            if not all(isinstance(v, (int, float)) for v in cols[f]):
                cols[f] = [str(v) for v in cols[f]]
        return Table(cols, index=[t.number for t in rows], index_name="trial")

    @property
    def why_infeasible(self) -> str:
        """Why no trial is feasible, summed over the trials: each reason, in how
        many trials it held, and of a constraint the trial closest to meeting it
        (``""`` when a trial is feasible or none has finished). Each trial's own
        reason is in :attr:`trials`."""
        if self.best_trial is not None:
            return ""
        done = [t for t in self.study.trials if t.state.name == "COMPLETE" and _info(t).get("reason") != _INTERRUPTED]
        counts: dict[str, int] = {}
        closest: dict[str, tuple[float, str]] = {}
        for t in done:
            info = _info(t)
            broken = info.get("broken", {})  # constraint → [left, right], as _judge keeps them
            for text, (left, right) in broken.items():
                key = f"constraint {text} does not hold"
                counts[key] = counts.get(key, 0) + 1
                off = abs(left - right) / max(abs(right), 1e-300)  # how far off, relative to the bound
                if key not in closest or off < closest[key][0]:
                    closest[key] = (off, f"closest {left:.4g} vs {right:.4g}")
            for key in info.get("failures", []):  # the other reasons, whole
                counts[key] = counts.get(key, 0) + 1
        if not counts:
            return ""
        parts = [
            f"{key} in {k} of {len(done)}" + (f" ({closest[key][1]})" if key in closest else "")
            for key, k in sorted(counts.items(), key=lambda kv: -kv[1])
        ]
        return f"no trial of {len(done)} is feasible: " + "; ".join(parts)

    def compare(
        self,
        n: int | None = None,
        seed: int | None = None,
        vary: Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> EvaluateResult:
        """The scenario's own values (set 0) and the best trial's (set 1) evaluated
        on other samples — by default the study's `n` and variations with seed
        ``seed + 1`` — so the best is not judged on the samples it was tuned on.
        Other keywords go to :func:`ftsc.evaluate`."""
        best = self.best_params
        if best is None:
            raise ConfigError(
                f"compare: nothing to compare: {self.why_infeasible or 'no trial of the study is feasible'}"
            )
        own = {p: _nominal(self.scenario, p) for p in best}
        seed = self.meta["seed"] + 1 if seed is None else seed
        return evaluate(
            self.scenario,
            [own, best],
            vary=self.meta["vary"] if vary is None else vary,
            n=self.meta["n"] if n is None else n,
            seed=seed,
            **kwargs,
        )

    def plot(self, *, fig: Any = None, ax: Any = None, title: str | None = None) -> Figure:
        """The objective by trial (feasible trials as dots, infeasible ones as crosses at
        the bottom, the best so far as a line, the baseline dashed) and, in a new
        figure or `fig`, each parameter against the objective.

        Parameters
        ----------
        fig : matplotlib Figure or SubFigure, optional
            Draw every panel here (an empty figure).
        ax : matplotlib Axes, optional
            Draw only the objective by trial, on this axes.
        title : str, optional
            The title (default: the scenario and the study's trials).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from . import plot as _plot

        fields: list[tuple[str, str]] = []
        for key, p in self.space.items():
            fields += [(key, key if p.kind != "odd_pair" else f"{key} (r/p)")]
        table = self.trials
        value = np.asarray(table["value"], dtype=float)
        ok = np.asarray(table["feasible"], dtype=bool)
        number = np.array(table.index, dtype=float)
        panels = 1 if ax is not None else 1 + len(fields)
        ncols = min(3, panels)
        nrows = math.ceil(panels / ncols)
        with _plot.style():
            canvas = _plot._figure(
                nrows, ncols, figsize=(4.0 * ncols, 3.2 * nrows), sharex=False, fig=fig, ax=ax, what="TuneResult.plot()"
            )
            axes = canvas.axes.flat
            a = axes[0]
            a.scatter(number[ok], value[ok], s=10, color="C0", label="trial")
            if np.any(~ok):
                low = np.nanmin(value[ok]) if np.any(ok) else 0.0
                a.scatter(
                    number[~ok],
                    np.full(int((~ok).sum()), low),
                    marker="x",
                    s=14,
                    color="0.4",
                    label=f"infeasible ({int((~ok).sum())})",
                )
            if np.any(ok):
                best = np.minimum.accumulate(np.where(ok, value, np.inf))
                a.step(number, np.where(np.isfinite(best), best, np.nan), where="post", color="C3", label="best so far")
            if math.isfinite(self.baseline_value):
                a.axhline(self.baseline_value, color="0.3", ls="--", lw=1, label="baseline")
            a.set_xlabel("trial")
            a.set_ylabel("objective")
            if np.any(ok) and np.nanmin(value[ok]) > 0 and np.nanmax(value[ok]) > 10 * np.nanmin(value[ok]):
                a.set_yscale("log")
                _plain_log_labels(a.yaxis)
            a.legend(loc="best")
            if ax is None:
                for i, (key, label) in enumerate(fields, 1):
                    a = axes[i]
                    p = self.space[key]
                    t_params = [t.params.get(key) for t in self.study.trials]
                    if p.kind == "odd_pair":
                        x = np.array(
                            [np.nan if v is None else (lambda pr: pr[1] / pr[0])(p.pairs()[int(v)]) for v in t_params]
                        )
                    elif p.kind == "choice":
                        x = np.array([np.nan if v is None else p.choices.index(v) for v in t_params], dtype=float)
                        a.set_xticks(range(len(p.choices)), [str(c) for c in p.choices])
                    else:
                        x = np.array([np.nan if v is None else float(v) for v in t_params])
                    a.scatter(x[ok], value[ok], s=10, c=number[ok], cmap="viridis")
                    if p.log:
                        a.set_xscale("log")
                        _plain_log_labels(a.xaxis)
                    if self.best_trial is not None:
                        bx = x[list(table.index).index(self.best_trial.number)]
                        a.scatter([bx], [self.best_value], marker="*", s=90, color="C3", zorder=3)
                    a.set_xlabel(label)
                    a.set_ylabel("objective")
                    if axes[0].get_yscale() == "log":
                        a.set_yscale("log")
                        _plain_log_labels(a.yaxis)
                for extra in list(axes)[1 + len(fields) :]:
                    extra.set_visible(False)
            done = int(ok.sum())
            canvas.title(
                title or f"{self.scenario.name}: {len(table)} trials ({done} feasible), best {self.best_value:.4g}"
            )
        return canvas.fig

    def __repr__(self) -> str:
        state = ", interrupted" if self.interrupted else ""
        return (
            f"<TuneResult {self.scenario.name!r}: {len(self.study.trials)} trials, best {self.best_value:.6g}"
            f" (baseline {self.baseline_value:.6g}){state}>"
        )


# --- the study ------------------------------------------------------------------------------
def _sampler(name: Any, seed: int, batch: int) -> Any:
    optuna = _optuna()
    if not isinstance(name, str):
        if isinstance(name, optuna.samplers.BaseSampler):
            return name
        raise ConfigError(f"sampler = {quote(name)}: use one of {', '.join(SAMPLERS)} or an optuna sampler")
    if name == "cmaes":
        try:  # Optuna imports it (and scipy) at the first CMA-ES trial: here, once, with a clear message
            import cmaes  # noqa: F401
        except ImportError as e:
            raise ImportError("the CMA-ES sampler needs cmaes: pip install 'ftsc[tune]'") from e
        # one generation per batch, from the middle of the space (Optuna deprecates x0:
        # the scenario's own values come in as the enqueued baseline trial instead)
        return optuna.samplers.CmaEsSampler(seed=seed, popsize=max(batch, 2), warn_independent_sampling=False)
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, constant_liar=True, multivariate=True)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    close = [s for s in SAMPLERS if s.startswith(name[:2])] if name else []
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ConfigError(f"sampler = {quote(name)}: unknown sampler{hint} (use one of {', '.join(SAMPLERS)})")


@contextlib.contextmanager
def _quiet_optuna() -> Iterator[None]:
    """Optuna's per-trial log lines and its experimental-feature warnings off."""
    optuna = _optuna()
    level = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            yield
    finally:
        optuna.logging.set_verbosity(level)


def _finished(study: Any) -> int:
    """Trials that count toward the budget: told complete or failed, not interrupted."""
    optuna = _optuna()
    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)
    return sum(1 for t in study.trials if t.state in states and _info(t).get("reason") != _INTERRUPTED)


def _baseline_missing(study: Any) -> bool:
    """Whether the baseline trial is to be enqueued: for a new study, and for a
    resumed one whose baseline trial never completed (stopped by Ctrl-C, or asked
    by a killed session), which a resumed study runs anew as any interrupted
    trial. A study begun without a baseline (``baseline=False``) stays so.

    Parameters
    ----------
    study : optuna.Study
        The study, with the trials read back from its storage.

    Returns
    -------
    bool
    """
    trials = study.get_trials(deepcopy=False)
    if not trials:
        return True
    marked = [t for t in trials if _info(t).get("baseline")]
    states = _optuna().trial.TrialState
    alive = (states.COMPLETE, states.WAITING, states.RUNNING)
    return bool(marked) and not any(t.state in alive for t in marked)


def _info(trial: Any) -> dict[str, Any]:
    """What ftsc keeps of a trial (:data:`ATTRS`)."""
    info = trial.user_attrs.get(ATTRS)
    return info if isinstance(info, dict) else {}


def _vary_strings(vary: Mapping[str, Any]) -> dict[str, str]:
    """Each distribution of `vary` in its string form (``str()`` of the parsed
    :class:`~ftsc.distributions.Distribution`): a table, ``"relative(±0.2)"`` and
    ``"relative(0.20)"`` are all ``"relative(0.2)"``, one form that a scenario's
    ``[montecarlo]`` table takes back and that a resumed study compares.

    Parameters
    ----------
    vary : mapping of str to distribution
        Field path → distribution in any form :func:`ftsc.distributions.parse`
        takes, checked already.

    Returns
    -------
    dict of str to str
    """
    return {str(k): str(parse(f"montecarlo.vary.{named(str(k))}", v)) for k, v in vary.items()}


def _stored_vary(vary: Any) -> Any:
    """The string forms (:func:`_vary_strings`) of a stored study's variations.

    Earlier versions stored each one as given, as ``str()`` even of a table, so
    a string that is no distribution is read as the table it prints; what is
    neither stays as it is (and differs from any variation now).

    Parameters
    ----------
    vary : object
        The ``vary`` of a stored study's ``ftsc`` attribute.

    Returns
    -------
    dict of str to str, or `vary` itself when it is no mapping
    """
    if not isinstance(vary, Mapping):
        return vary
    out: dict[str, Any] = {}
    for k, v in vary.items():
        out[k] = v
        for form in (v, _literal(v)):
            try:
                out[k] = str(parse(str(k), form))
            except ConfigError:
                continue
            break
    return out


def _literal(text: Any) -> Any:
    """The Python literal `text` spells, or None."""
    try:
        return ast.literal_eval(text) if isinstance(text, str) else None
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return None


def _check_resumed(study: Any, meta: dict[str, Any], where: str) -> None:
    """A study loaded from storage must have been made with the same scenario, space,
    objective, constraints and samples, else its trials mean something else."""
    old = study.user_attrs.get("ftsc")
    if old is None:
        if study.trials:
            raise ConfigError(f"{where}: holds trials that ftsc.tune did not make; give another study name")
        study.set_user_attr("ftsc", meta)
        return
    for key in ("scenario", "space", "objective", "constraints", "max_failure_rate", "vary", "n", "seed"):
        then = _stored_vary(old.get(key)) if key == "vary" else old.get(key)
        if then != meta.get(key):
            raise ConfigError(
                f"{where}: was made with another {key} ({quote(old.get(key))} there, {quote(meta.get(key))} now): "
                "resume it with the same settings, or give another study name or storage"
            )


def _check_pairs(study: Any, params: dict[str, Param], where: str) -> None:
    """Refuses a stored study whose odd pairs were indexed otherwise.

    An odd pair's trial value is an index into :meth:`Param.pairs`. Before ftsc
    kept every ratio, an ``odd_pair(LOW, HIGH)`` with ``LOW > 1`` had fewer pairs
    (today's minus the ratios whose lowest terms have ``r < LOW``), so a stored
    index would now decode to another power. Equal counts mean equal lists: the
    old pairs are a subset of today's, in the same order.

    Parameters
    ----------
    study : optuna.Study
        The stored study.
    params : dict of str to Param
        The search space.
    where : str
        The study, for the message.

    Raises
    ------
    ConfigError
        When a stored trial's index range is not that of the pairs of its space.
    """
    for key, p in params.items():
        if p.kind != "odd_pair":
            continue
        high = len(p.pairs()) - 1
        for t in study.get_trials(deepcopy=False):
            d = t.distributions.get(key)
            if d is not None and getattr(d, "high", high) != high:
                raise ConfigError(
                    f"{where}: space.{named(key)} = {p}: trial {t.number} indexes {d.high + 1} pairs, the space has "
                    f"{high + 1} (an earlier ftsc left out ratios below LOW): its indices mean other powers now; "
                    "give another study name or storage"
                )


def tune(
    scenario: ScenarioLike,
    space: Mapping[str, Any],
    objective: str | Callable[[MonteCarloResult], float],
    vary: Mapping[str, Any] | None = None,
    n: int = 32,
    trials: int = 100,
    batch: int = 8,
    seed: int = 0,
    sampler: Any = "cmaes",
    constraints: Sequence[str] = (),
    max_failure_rate: float = 0.0,
    storage: str | None = None,
    study_name: str | None = None,
    baseline: bool = True,
    threads: int | None = None,
    executor: cf.Executor | None = None,
    progress: bool = True,
) -> TuneResult:
    """Tunes fields of `scenario` to minimise `objective` over `n` Monte Carlo samples.

    Parameters
    ----------
    scenario : str, path, Scenario or dict
        Anything :func:`ftsc.simulate` takes.
    space : mapping
        Field path → range: ``"0.5:5"``, ``"0.01:10:log"``, ``"1:9:int"``,
        ``"choice(5, 7, 9)"``, a ``(low, high)`` tuple or a :class:`Param`;
        ``"controller.position.p/r": "odd_pair(15)"`` tunes FTSC's power r/p over
        odd ``p > r`` (:func:`parse_space`).
    objective : str or callable
        An :class:`ftsc.evaluate.Expression` to minimise, such as
        ``"mean(IAE.x + IAE.y + IAE.z) + 0.01 * p95(effort.Uz)"``, aggregated over
        the trial's finished runs; or a function of the trial's runs (a
        :class:`ftsc.MonteCarloResult`) returning a float.
    vary : mapping, optional
        Field path → distribution of the samples (:func:`ftsc.monte_carlo`); the
        same n samples for every trial (common random numbers). No tuned field
        may be varied. Kept in the study (and in ``best_scenario``) in the string
        form of :func:`ftsc.distributions.parse`, so that a table and
        ``"relative(±0.2)"`` resume a study made with ``"relative(0.2)"``.
    n : int
        Samples per trial.
    trials : int
        Trials of the study in all: a resumed study runs only what is missing.
    batch : int
        Trials evaluated together (one :func:`ftsc.evaluate` of batch × n runs);
        for CMA-ES also its population size.
    seed : int
        The samples' seed; the sampler's is derived from it and the trials so far.
    sampler : str or optuna sampler
        ``"cmaes"`` (population `batch`, from the middle of the space; choices
        are sampled at random), ``"tpe"`` or ``"random"``.
    constraints : sequence of str
        Comparisons that a feasible trial meets, such as
        ``"p95(settling_time.z) <= 4"`` or ``"max(overshoot.x) < 0.1"``. An
        infeasible trial never becomes the best; it is told to the sampler as
        :data:`PENALTY` × (1 + its violation).
    max_failure_rate : float
        The largest fraction of a trial's runs that may fail (not ``ok``: invalid,
        diverged, unsound); the objective uses the finished runs.
    storage : str, optional
        An Optuna storage URL (``"sqlite:///tune.db"``): the study is kept there
        and resumed (same name and settings) when it exists. Default: in memory.
    study_name : str, optional
        The study's name in the storage (default: ``"ftsc-" + scenario name``).
    baseline : bool
        Make the scenario's own values the first trial (when they are in the space).
        A resumed study whose baseline trial was interrupted runs it anew.
    threads, executor
        As for :func:`ftsc.evaluate`.
    progress : bool
        A progress bar of the trials.

    Returns
    -------
    TuneResult
        The best values, ``best_scenario``, the trials table, the study and
        ``plot()``. Ctrl-C stops after the runs that finished: their trials are
        kept (``interrupted = True``).

    Raises
    ------
    ConfigError
        For a bad space, objective or constraint (naming the bad token and the
        closest valid name), a tuned field that is also varied, bad counts, or a
        stored study made with other settings.
    ImportError
        Without Optuna (``pip install 'ftsc[tune]'``).
    """
    sc = as_scenario(scenario)
    params = parse_space(sc, space)
    if callable(objective):
        expr = None
        objective_text = f"callable {getattr(objective, '__qualname__', type(objective).__name__)}"
    else:
        expr = Expression(objective, "objective")
        objective_text = expr.text
    if isinstance(constraints, str):
        constraints = [constraints]
    checks = [Expression(c, "constraint", compare=True) for c in constraints]
    # the signals derived columns need (saturation_time: rotor_speed), else metrics only
    signals = sorted({s for e in ([expr] if expr is not None else []) + checks for s in e.signals}) or None
    n = count("n", n, 1, N_LIMIT, " (samples per trial)")
    trials = count("trials", trials, 1, None)
    batch = count("batch", batch, 1, 100_000)
    seed = count("seed", seed, 0, SEED_LIMIT)
    if (
        isinstance(max_failure_rate, bool)
        or not isinstance(max_failure_rate, (int, float))
        or not 0 <= max_failure_rate <= 1
    ):
        raise ConfigError(f"max_failure_rate = {quote(max_failure_rate)}: must be a number in [0, 1]")
    vary_spec_ = sc.montecarlo.get("vary", {}) if vary is None else vary
    if not isinstance(vary_spec_, Mapping):
        raise ConfigError(f"vary = {quote(vary_spec_)}: must be a mapping of field path → distribution")
    tuned = {f for key, p in params.items() for f in (_pair_paths(key) if p.kind == "odd_pair" else (key,))}
    both = sorted(tuned & {str(k) for k in vary_spec_})
    if both:
        raise ConfigError(f"vary.{named(both[0])}: also in the space; a tuned field cannot be varied over the samples")
    # checks vary and the rest before anything runs: one sample of the scenario as it is
    evaluate(sc, [{}], vary=vary_spec_, n=0, seed=seed, progress=False)
    vary_strings = _vary_strings(vary_spec_)
    optuna = _optuna()
    meta = {
        "scenario": sc.to_dict(),
        "space": {k: str(p) for k, p in params.items()},
        "objective": objective_text,
        "constraints": [c.text for c in checks],
        "max_failure_rate": float(max_failure_rate),
        "vary": vary_strings,
        "n": n,
        "seed": seed,
    }
    name = study_name if study_name is not None else f"ftsc-{sc.name}"
    if not isinstance(name, str) or not name:
        raise ConfigError(f"study_name = {quote(name)}: must be a non-empty string")
    x0 = {k: v for k, p in params.items() if (v := p.encode(k, sc)) is not None}
    with _quiet_optuna():
        _sampler(sampler, 0, batch)  # a bad name is refused before a database is made
        try:
            existing = optuna.load_study(study_name=name, storage=storage) if storage is not None else None
        except KeyError:
            existing = None
        except Exception as e:  # a bad URL, a file that is no database, …
            raise ConfigError(f"storage = {quote(storage)}: cannot open it ({type(e).__name__}: {e})") from None
        done_before = _finished(existing) if existing is not None else 0
        chosen = _sampler(sampler, (seed * 1_000_003 + done_before) % 2**32, batch)
        # the study runs in memory; a storage gets each batch's finished trials (with
        # the sampler's state in their system attributes) in one write per trial, where
        # Optuna's own use of a database costs ~0.1 s a trial on SQLite (a commit per
        # parameter and attribute, every trial read back at each ask)
        study = optuna.create_study(study_name=name, direction="minimize", sampler=chosen)
        stored = None
        if storage is not None:
            try:
                stored = optuna.create_study(
                    storage=storage, study_name=name, direction="minimize", load_if_exists=True
                )
            except Exception as e:
                raise ConfigError(f"storage = {quote(storage)}: cannot open it ({type(e).__name__}: {e})") from None
            _check_resumed(stored, meta, f"study {name!r} in {storage}")
            _check_pairs(stored, params, f"study {name!r} in {storage}")
            for t in stored.trials:  # asked by a session that was killed while telling: never told
                if t.state == optuna.trial.TrialState.RUNNING:
                    stored.tell(t.number, state=optuna.trial.TrialState.FAIL)
            study.add_trials(stored.get_trials(deepcopy=False))
        study.set_user_attr("ftsc", meta)
        if baseline and len(x0) == len(params) and _baseline_missing(study):
            study.enqueue_trial(x0, user_attrs={ATTRS: {"baseline": True}})
        return _run(
            study,
            stored,
            sc,
            params,
            meta,
            expr,
            objective,
            checks,
            float(max_failure_rate),
            trials,
            batch,
            vary_spec_,
            signals,
            threads,
            executor,
            progress,
        )


def _run(
    study: Any,
    stored: Any,
    sc: Scenario,
    params: dict[str, Param],
    meta: dict[str, Any],
    expr: Expression | None,
    objective: Any,
    checks: list[Expression],
    max_failure_rate: float,
    trials: int,
    batch: int,
    vary: Mapping[str, Any],
    signals: list[str] | None,
    threads: int | None,
    executor: cf.Executor | None,
    progress: bool,
) -> TuneResult:
    """The ask/evaluate/tell rounds until the study has `trials` trials or Ctrl-C;
    after each round the new finished trials go to `stored` (None: no storage)."""
    distributions = {k: p.distribution() for k, p in params.items()}
    t0 = time.perf_counter()
    batch_seconds, runs = 0.0, 0
    done = _finished(study)
    bar = _progress(trials, progress, desc="tune", unit="trial")
    if bar is not None:
        bar.update(min(done, trials))
    pending: list[Any] = []
    interrupted = False
    # the trials in the storage already: those copied from it, all finished (the
    # enqueued baseline trial of a new study is waiting)
    kept = sum(1 for t in study.get_trials(deepcopy=False) if t.state.is_finished())
    # a storage is written on a thread of its own while the next batch runs, so that
    # Optuna's ORM (~70 ms a trial on SQLite) overlaps the runs instead of adding to
    # them; one write at a time, in order, each awaited before the next
    writer = cf.ThreadPoolExecutor(1, thread_name_prefix="ftsc-tune-store") if stored is not None else None
    writing: list[cf.Future] = []

    def store() -> None:
        nonlocal kept
        new = [t for t in study.get_trials(deepcopy=False)[kept:] if t.state.is_finished()]
        kept += len(new)
        if writer is not None and new:
            for fut in writing:
                fut.result()  # the previous write, done (its error, if any, raised here)
            writing[:] = [writer.submit(stored.add_trials, new)]

    try:
        while done < trials:
            pending = [study.ask(distributions) for _ in range(min(batch, trials - done))]
            sets = []
            for trial in pending:
                values: dict[str, Any] = {}
                for key, p in params.items():
                    values.update(p.decode(key, trial.params[key]))
                sets.append(values)
            t1 = time.perf_counter()
            res = evaluate(
                sc,
                sets,
                vary=vary,
                n=meta["n"],
                seed=meta["seed"],
                threads=threads,
                executor=executor,
                progress=False,
                signals=signals,
            )
            batch_seconds += time.perf_counter() - t1
            runs += len(res)
            for k, trial in enumerate(pending):
                if not res.complete[k]:
                    _interrupt(study, trial)
                    continue
                value, violation, info = _judge(res.set(k), expr, objective, checks, max_failure_rate)
                trial.set_user_attr(ATTRS, {**_info(trial), **info})
                if info["reason"]:
                    study.tell(trial, PENALTY * (1 + min(violation, _MAX_VIOLATION)))
                else:
                    study.tell(trial, value)
                done += 1
                if bar is not None:
                    bar.update(1)
            pending = []
            store()
            best = [t.value for t in study.get_trials(deepcopy=False) if t.value is not None and t.value < PENALTY]
            if bar is not None and best:
                bar.set_postfix(best=f"{min(best):.4g}")
            if res.partial:
                interrupted = True
                break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        for trial in pending:  # asked, never told: interrupted
            with contextlib.suppress(Exception):
                _interrupt(study, trial)
        try:
            store()
            for fut in writing:
                fut.result()
        finally:
            if writer is not None:
                writer.shutdown(wait=True)
            if bar is not None:
                bar.close()
    result = stored if stored is not None else study
    out = TuneResult(result, sc, params, meta, interrupted, time.perf_counter() - t0, batch_seconds, runs)
    why = out.why_infeasible
    if why and not interrupted:
        # best_value is NaN and best_params None: say why rather than leave it to be found
        warnings.warn(f"ftsc.tune: {why}", RuntimeWarning, stacklevel=3)
    return out


def _interrupt(study: Any, trial: Any) -> None:
    """Tells a trial whose runs did not all finish: failed, marked interrupted."""
    optuna = _optuna()
    trial.set_user_attr(ATTRS, {**_info(trial), "reason": _INTERRUPTED, "feasible": False})
    study.tell(trial, state=optuna.trial.TrialState.FAIL)


def _judge(
    runs: MonteCarloResult,
    expr: Expression | None,
    objective: Any,
    checks: list[Expression],
    max_failure_rate: float,
) -> tuple[float, float, dict[str, Any]]:
    """A trial's objective, how far it is from feasible (the excess failure rate
    plus each constraint's violation; 0 if feasible) and what is kept of it
    (:data:`ATTRS`: the objective, the failure rate, the constraints' left sides,
    whether it is feasible and if not, why)."""
    rate = runs.failure_rate
    try:
        value = float(expr.value(runs) if expr is not None else objective(runs))
        why = "" if math.isfinite(value) else f"objective is {value}"
    except Exception as e:  # the user's function: its error makes the trial infeasible, with the reason
        if expr is not None:
            raise
        value, why = math.nan, f"objective raised {type(e).__name__}: {e}"
    # what TuneResult.why_infeasible sums up: the reasons other than constraints
    # (objective, failure rate) by their kind, the broken constraints with their sides
    failures = [why.split(":")[0]] if why else []  # "objective is nan", "objective raised ValueError"
    violation = _MAX_VIOLATION if why else 0.0
    reasons = [why] if why else []
    if rate > max_failure_rate:
        bad = ~runs.ok
        first = str(runs.table["message"][bad][0]) if np.any(bad) else ""
        reasons.append(f"failure rate {rate:.3g} > {max_failure_rate:g} (e.g. {first[:200]})")
        failures.append(f"failure rate > {max_failure_rate:g}")
        violation += rate - max_failure_rate
    sides, broken = {}, {}
    for c in checks:
        left, right = c.sides(runs)
        sides[c.text] = left
        if not c.holds(runs):
            reasons.append(f"constraint {c.text} does not hold ({left:.4g} vs {right:.4g})")
            broken[c.text] = [left, right]
            violation += c.violation(runs)
    reason = "; ".join(reasons)
    info: dict[str, Any] = {"objective": value, "failure_rate": rate, "feasible": not reason, "reason": reason}
    if failures:
        info["failures"] = failures
    if broken:
        info["broken"] = broken
    if checks:
        info["constraints"] = sides
    return value, violation, info
