"""Run metrics (docs/semantics.md §12): signal-level functions, per-run metrics,
and a side-by-side comparison of several runs.

The core computes the full-run metrics online (``SimResult.metrics``);
:func:`compute` (also :meth:`ftsc.SimResult.compute_metrics`) returns those, or
recomputes them in NumPy from the recorded signals — over the whole run or over a
window ``t >= t_from`` (for example the IAE after a disturbance switches on at
t = 3 s). :func:`compare` (``ftsc.compare``) tabulates several runs.

Conventions (the same as the core's, docs/semantics.md §12):

- Integrals (IAE = ∫|e|, ISE = ∫e², ITAE = ∫t|e|, effort = ∫U²) use the trapezoid
  rule on the recorded samples. In a window, the integral runs over the recorded
  samples with ``t >= t_from``, and ITAE keeps the absolute time ``t`` as weight.
- ``final_error`` is the signed error at the last sample.
- ``overshoot`` and ``settling_time`` are step-response metrics, measured against
  the final set-point ``y_set`` of a set-point reference (kinds ``constant`` and
  ``step``: for a smoothed step, its target, not the smoothed reference), as
  python-control's ``step_info`` does; the other tracking metrics use the error
  ``e`` against the reference itself.
- ``overshoot`` is ``max(0, max sign(step)·(y − y_set))``: how far past the
  set-point the channel went, in the channel's units (m or rad), not a
  percentage. ``NaN`` for channels without a step (φ and θ, whose references come
  from the attitude command filter, references that are not set-points, and any
  channel whose step is zero).
- ``settling_time`` is the time of the last sample with ``|y − y_set| > band·|step|``
  (the settling band, :data:`SETTLING_BAND`); the window's start (0 for the full run) if there is none; ``NaN`` if
  the last sample is outside the band or the channel has no step.
- ``chattering`` is the total variation ``Σ |U_{k+1} − U_k|`` of each control. The
  core sums it over every integration step; recomputed here it is over the
  recorded samples, which is the same thing when ``record_every = 1`` (the
  default) and a lower bound otherwise.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, cast

import numpy as np

from . import schema
from .errors import ConfigError, did_you_mean, quote
from .table import Table

__all__ = [
    "CONTROL_METRICS",
    "METRICS",
    "compare",
    "compute",
    "effort",
    "final_error",
    "iae",
    "ise",
    "itae",
    "overshoot",
    "settling_time",
    "step_sizes",
    "total_variation",
    "trapezoid",
]

#: Metric names, in the core's order; those over the control channels (Ux, Uy, Uz,
#: τx, τy, τz) — the others are over the tracking channels (x, y, z, φ, θ, ψ); the
#: width of the settling band as a fraction of the step.
METRICS, CONTROL_METRICS, SETTLING_BAND = schema.METRICS, schema.CONTROL_METRICS, schema.SETTLING_BAND


# --- signal-level functions ---------------------------------------------------------
def _signal(t: np.ndarray | None, y: Any) -> tuple[np.ndarray | None, np.ndarray]:
    y = np.asarray(y, dtype=np.float64)
    if y.ndim == 0 or y.ndim > 2:
        raise ValueError(f"a signal must be (n,) or (n, channels), not {y.shape}")
    if t is not None:
        t = np.asarray(t, dtype=np.float64)
        if t.ndim != 1 or t.shape[0] != y.shape[0]:
            raise ValueError(f"t {t.shape} does not match the signal {y.shape}")
    return t, y


def trapezoid(t: Any, y: Any) -> np.ndarray | float:
    """∫ y dt by the trapezoid rule along the first axis.

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s), increasing.
    y : array_like
        ``(n,)`` or ``(n, k)`` samples.

    Returns
    -------
    float or ndarray
        A float for ``(n,)``, ``(k,)`` for ``(n, k)``; 0 for fewer than two samples.

    Raises
    ------
    ValueError
        When `y` is not 1-D or 2-D, or `t` does not match its first axis.

    Examples
    --------
    >>> trapezoid([0.0, 1.0, 2.0], [0.0, 1.0, 2.0])
    2.0
    """
    t, y = _signal(t, y)
    if y.shape[0] < 2:
        out = np.zeros(y.shape[1:])
    else:
        h = np.diff(t).reshape((-1,) + (1,) * (y.ndim - 1))
        out = np.sum(0.5 * h * (y[1:] + y[:-1]), axis=0)
    return float(out) if y.ndim == 1 else out


def iae(t: Any, e: Any) -> np.ndarray | float:
    """Integral of the absolute error ∫|e| dt (trapezoid rule).

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    e : array_like
        ``(n,)`` or ``(n, k)`` errors.

    Returns
    -------
    float or ndarray
        A float, or one value per channel.

    Examples
    --------
    >>> iae([0.0, 1.0, 2.0], [-1.0, 0.0, 1.0])
    1.0
    """
    return trapezoid(t, np.abs(np.asarray(e, dtype=np.float64)))


def ise(t: Any, e: Any) -> np.ndarray | float:
    """Integral of the squared error ∫e² dt (trapezoid rule).

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    e : array_like
        ``(n,)`` or ``(n, k)`` errors.

    Returns
    -------
    float or ndarray
        A float, or one value per channel.
    """
    e = np.asarray(e, dtype=np.float64)
    return trapezoid(t, e * e)


def itae(t: Any, e: Any) -> np.ndarray | float:
    """Integral of the time-weighted absolute error ∫t|e| dt, weighted by the
    absolute time ``t`` (also over a window that starts later).

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    e : array_like
        ``(n,)`` or ``(n, k)`` errors.

    Returns
    -------
    float or ndarray
        A float, or one value per channel.
    """
    t, e = _signal(t, e)
    w = t if e.ndim == 1 else t[:, None]
    return trapezoid(t, w * np.abs(e))


def effort(t: Any, u: Any) -> np.ndarray | float:
    """Control effort ∫U² dt (trapezoid rule).

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    u : array_like
        ``(n,)`` or ``(n, k)`` controls.

    Returns
    -------
    float or ndarray
        A float, or one value per channel.
    """
    u = np.asarray(u, dtype=np.float64)
    return trapezoid(t, u * u)


def final_error(e: Any) -> np.ndarray | float:
    """The signed error at the last sample.

    Parameters
    ----------
    e : array_like
        ``(n,)`` or ``(n, k)`` errors.

    Returns
    -------
    float or ndarray
        ``e[-1]``: a float, or a copy of the last row.
    """
    _, e = _signal(None, e)
    return float(e[-1]) if e.ndim == 1 else e[-1].copy()


def _steps(step: Any, width: int | None) -> np.ndarray:
    s = np.asarray(step, dtype=np.float64)
    if width is None:
        if s.ndim != 0:
            raise ValueError("a (n,) signal takes a scalar step")
        return s.reshape(1)
    return np.broadcast_to(s, (width,)).astype(np.float64)


def overshoot(e: Any, step: Any) -> np.ndarray | float:
    """Peak excursion past the reference, ``max(0, max sign(step)·e)``, in the
    signal's units (not a percentage).

    ``e = y − y_ref`` starts near ``−step``; a positive `step` overshoots where
    ``e > 0``.

    Parameters
    ----------
    e : array_like
        ``(n,)`` or ``(n, k)`` errors against the final set-point.
    step : float or array_like
        The step each channel makes (set-point − initial): a scalar, or one value
        per channel.

    Returns
    -------
    float or ndarray
        The overshoot per channel; ``NaN`` where the step is 0 or NaN.

    Examples
    --------
    >>> overshoot([-2.0, -0.5, 0.1, 0.0], 2.0)
    0.1
    """
    _, e = _signal(None, e)
    e2 = e[:, None] if e.ndim == 1 else e
    steps = _steps(step, None if e.ndim == 1 else e.shape[1])
    out = np.full(e2.shape[1], np.nan)
    for k, s in enumerate(steps):
        if np.isfinite(s) and s != 0.0 and e2.shape[0]:
            out[k] = max(0.0, float(np.max(math.copysign(1.0, s) * e2[:, k])))
    return float(out[0]) if e.ndim == 1 else out


def settling_time(t: Any, e: Any, step: Any, band: float = SETTLING_BAND) -> np.ndarray | float:
    """Time of the last sample with ``|e| > band·|step|``.

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    e : array_like
        ``(n,)`` or ``(n, k)`` errors against the final set-point.
    step : float or array_like
        The step each channel makes: a scalar, or one value per channel.
    band : float
        The band as a fraction of ``|step|`` (default :data:`SETTLING_BAND`, 2 %).

    Returns
    -------
    float or ndarray
        Per channel: the time of the last sample outside the band; ``t[0]`` if no
        sample is outside; ``NaN`` if the last sample is outside the band or the
        step is 0 or NaN.

    Examples
    --------
    >>> settling_time([0.0, 1.0, 2.0, 3.0], [-2.0, -0.5, 0.01, 0.0], 2.0)
    1.0
    """
    t, e = _signal(t, e)
    e2 = e[:, None] if e.ndim == 1 else e
    steps = _steps(step, None if e.ndim == 1 else e.shape[1])
    out = np.full(e2.shape[1], np.nan)
    for k, s in enumerate(steps):
        if not (np.isfinite(s) and s != 0.0) or not e2.shape[0]:
            continue
        outside = np.abs(e2[:, k]) > band * abs(s)
        if outside[-1]:
            continue
        idx = np.flatnonzero(outside)
        out[k] = float(t[idx[-1]]) if idx.size else float(t[0])
    return float(out[0]) if e.ndim == 1 else out


def total_variation(u: Any) -> np.ndarray | float:
    """Total variation ``Σ_k |u_{k+1} − u_k|`` along the first axis.

    It is the chattering index of docs/semantics.md §12 when `u` is sampled at
    every integration step, and a lower bound of it otherwise.

    Parameters
    ----------
    u : array_like
        ``(n,)`` or ``(n, k)`` controls.

    Returns
    -------
    float or ndarray
        A float, or one value per channel.

    Examples
    --------
    >>> total_variation([0.0, 1.0, -1.0])
    3.0
    """
    _, u = _signal(None, u)
    out = np.sum(np.abs(np.diff(u, axis=0)), axis=0)
    return float(out) if u.ndim == 1 else out


# --- per run -------------------------------------------------------------------------
def step_sizes(result: Any) -> np.ndarray:
    """The step ``set-point − initial`` each channel x, y, z, φ, θ, ψ of a run was
    asked to make, as the core used it.

    Parameters
    ----------
    result : SimResult
        The run.

    Returns
    -------
    ndarray
        ``(6,)``; NaN for φ, θ, for zero steps and for references that are not
        set-points (kinds other than ``constant`` and ``step``).
    """
    out = np.array(result.step, dtype=np.float64)
    out[out == 0.0] = np.nan  # nothing to settle
    return out


def _window(t: np.ndarray, t_from: float | None, t_to: float | None) -> np.ndarray:
    if len(t) < 2:
        tol = 0.0
    else:
        tol = 1e-6 * float(np.min(np.diff(t)))
    mask = np.ones(t.shape, dtype=bool)
    if t_from is not None:
        mask &= t >= t_from - tol
    if t_to is not None:
        mask &= t <= t_to + tol
    return mask


def compute(
    result: Any, t_from: float | None = None, t_to: float | None = None, *, recompute: bool = False
) -> dict[str, np.ndarray]:
    """The metrics of a run (docs/semantics.md §12), whole or over a window.

    Parameters
    ----------
    result : SimResult
        The run.
    t_from, t_to : float, optional
        The window ``t_from <= t <= t_to`` of recorded samples; either end may be
        left open.
    recompute : bool
        Without a window, recompute the full-run metrics in NumPy instead of
        returning the core's.

    Returns
    -------
    dict of str to ndarray
        ``{name: array(6)}`` for every name of :data:`METRICS`, over the tracking
        or the control channels. Without a window (and with ``recompute=False``)
        copies of the core's full-run metrics (``result.metrics``); otherwise
        computed from the recorded samples (module docstring: the conventions; the
        chattering index then sums over the recorded samples, identical to the
        core's when ``record_every = 1``).

    Raises
    ------
    ConfigError
        For a window end that is not a number.
    ValueError
        When no recorded sample lies in the window.
    """
    if t_from is None and t_to is None and not recompute:
        return {k: np.array(v, dtype=np.float64) for k, v in result.metrics.items()}
    for label, v in (("t_from", t_from), ("t_to", t_to)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real) or math.isnan(v)):
            raise ConfigError(f"{label} = {quote(v)}: must be a time in seconds (a number), or None")
    mask = _window(result.t, t_from, t_to)
    if not mask.any():
        raise ValueError(
            f"no recorded sample in the window [{t_from}, {t_to}] (run covers {result.t[0]}…{result.t[-1]} s)"
        )
    t = result.t[mask]
    e = result.error[mask]
    u = np.hstack([result.virtual_control, result.torque])[mask]
    step = step_sizes(result)
    # overshoot and settling: the step response against the final set-point
    offset = np.hstack([result.position, result.attitude])[mask] - result.set_point
    # samples of the six channels (two-dimensional): every metric is a (6,) array, never a float
    return cast(
        "dict[str, np.ndarray]",
        {
            "IAE": iae(t, e),
            "ISE": ise(t, e),
            "ITAE": itae(t, e),
            "final_error": final_error(e),
            "overshoot": overshoot(offset, step),
            "settling_time": settling_time(t, offset, step),
            "effort": effort(t, u),
            "chattering": total_variation(u),
        },
    )


# --- several runs --------------------------------------------------------------------
def _as_runs(results: Any, taken: Sequence[str] = ()) -> list[tuple[str, Any]]:
    """``(column name, result)`` per run: a mapping's keys, else the runs' names
    made unique with ``#2``, … (`taken`: the table's index names, which a
    column must not repeat)."""
    if isinstance(results, Mapping):
        out = [(str(k), v) for k, v in results.items()]
        given: dict[str, Any] = {}
        for (col, _), k in zip(out, results):
            if col in given:
                raise ConfigError(f"results: keys {given[col]!r} and {k!r} both name the column {col!r}")
            if col in taken:
                raise ConfigError(f"results: key {k!r} is the name of an index level ({', '.join(taken)})")
            given[col] = k
        return out
    if hasattr(results, "metrics") and hasattr(results, "scenario"):
        results = [results]
    results = list(results)
    names = [r.name for r in results]
    seen: dict[str, int] = {n: 1 for n in taken}
    out = []
    for n, r in zip(names, results):
        seen[n] = seen.get(n, 0) + 1
        out.append((n if seen[n] == 1 else f"{n}#{seen[n]}", r))
    return out


def compare(
    results: Any, metrics: Iterable[str] | None = None, t_from: float | None = None, t_to: float | None = None
) -> Table:
    """Tabulates the metrics of several runs side by side.

    Parameters
    ----------
    results : SimResult, sequence of SimResult, or mapping of str to SimResult
        The runs; columns are named after them (made unique with ``#2``, … if need
        be), or after the keys of a mapping.
    metrics : str or iterable of str, optional
        A metric name or names (default: all of :data:`METRICS`, in order).
    t_from, t_to : float, optional
        A window, as in :func:`compute`.

    Returns
    -------
    Table
        Rows ``(metric, channel)`` (index levels ``"metric"``, ``"channel"``) —
        the tracking channels for the tracking metrics, the control channels for
        the control metrics — and one column per run. ``.to_pandas()`` gives a
        DataFrame with a MultiIndex.

    Raises
    ------
    ConfigError
        For an unknown metric (the closest suggested), or a mapping's keys that
        name one column twice (``1`` and ``"1"``) or an index level.
    ValueError
        When no results are given.
    """
    if isinstance(metrics, str):  # one metric, not its letters
        metrics = [metrics]
    names = list(metrics) if metrics is not None else list(METRICS)
    unknown = [m for m in names if m not in METRICS]
    if unknown:
        hint = did_you_mean(unknown[0], METRICS)
        raise ConfigError(f"metrics: unknown metric(s) {unknown}{hint} (known: {', '.join(METRICS)})")
    runs = _as_runs(results, ("metric", "channel"))
    if not runs:
        raise ValueError("compare() needs at least one result")
    per_run = {col: compute(r, t_from, t_to) for col, r in runs}
    index = [(m, ch) for m in names for ch in schema.metric_channels(m)]
    columns = {col: np.concatenate([per_run[col][m] for m in names]) if names else np.zeros(0) for col, _ in runs}
    return Table(columns, index=index, index_name=("metric", "channel"))
