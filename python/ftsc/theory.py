"""Finite-time bounds of the FTSC design (docs/semantics.md §13; paper Lemma 3.1,
(27), (31), (36)) next to the times a simulated run actually takes.

Lemma 3.1: if ``V̇ + a V + b V^g <= 0`` with ``a, b > 0``, ``0 < g < 1``, then V
reaches 0 no later than

    T(a, b, g, V0) = 1/(a (1 − g)) · ln((a V0^(1−g) + b) / b).

- Reaching phase (31), per channel: ``a = 2 k_n``, ``b = (τ^(−r/p) − ε) 2^((r+p)/(2p))``,
  ``g = (r+p)/(2p)``, ``V0 = s(0)²/2`` → ``T_r1``. ε is the bound on the observer's
  estimation error (0 without a DO); the bound needs ``τ^(−r/p) > ε`` and is
  infinite otherwise.
- Sliding phase (36): ``a = 2α``, ``b = β 2^((γ+1)/2)``, ``g = (γ+1)/2``,
  ``V0 = e(0)²/2`` → ``T_r2``; ``T_r = T_r1 + T_r2``.

These bound the *ideal* design, in which ``ṡ`` is exactly what (23) asks. The
simulated loop runs (25) as printed, which drops ``α ė + βγ|e|^(γ−1) ė`` from
``ṡ`` (docs/semantics.md, Errata), so a simulated time can exceed its bound; the tables here
report both and say which way each channel goes. Nothing is clipped or hidden.

Simulated times: the first recorded time after which ``|s|`` (resp. ``|e|``)
stays inside the band ``max(rel_band·|x(0)|, abs_band)`` until the end of the
run (defaults ``rel_band = 1e-3``, ``abs_band = 1e-6``); ``NaN`` if it is outside
at the last sample. Note this differs from the 2 % ``settling_time`` metric
(docs/semantics.md §12), a wider band on ``e`` only.

The functions take a :class:`ftsc.SimResult`: the caller simulates
(``theory.settling_time_bound(ftsc.simulate("case1"))``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import schema
from .errors import ConfigError, quote
from .result import SimResult
from .table import Table

__all__ = [
    "CHANNELS",
    "bound_rows",
    "entry_time",
    "ftsc_gains",
    "lemma_time",
    "manifold_time_bound",
    "reaching_time_bound",
    "settling_time_bound",
]

#: The channels of the bounds, x … ψ (the tracking channels).
CHANNELS: tuple[str, ...] = schema.CHANNELS
# the gain group of each channel (docs/semantics.md §1: position, then attitude)
_GROUP = ("position",) * 3 + ("attitude",) * 3


def lemma_time(a: float, b: float, g: float, v0: float) -> float:
    """Lemma 3.1, (27): the settling-time bound of ``V̇ + a V + b V^g <= 0``,
    ``T = ln((a V0^(1−g) + b) / b) / (a (1 − g))``.

    Parameters
    ----------
    a : float
        The linear rate, ``a > 0``.
    b : float
        The finite-time gain (``b <= 0``: no finite-time term).
    g : float
        The exponent, ``0 < g < 1``.
    v0 : float
        ``V(0) >= 0``, finite.

    Returns
    -------
    float
        The bound (s): ``inf`` when ``b <= 0``, 0 when ``v0 = 0``.

    Raises
    ------
    ValueError
        When `a`, `g` or `v0` break the rules above.

    Examples
    --------
    >>> round(lemma_time(1.0, 1.0, 0.5, 1.0), 6)   # 2 ln 2
    1.386294
    """
    if not (a > 0.0 and 0.0 < g < 1.0):
        raise ValueError(f"Lemma 3.1 needs a > 0 and 0 < g < 1 (a = {a}, g = {g})")
    if v0 < 0.0 or not math.isfinite(v0):
        raise ValueError(f"V0 must be finite and >= 0, not {v0}")
    if b <= 0.0:
        return math.inf
    return 1.0 / (a * (1.0 - g)) * math.log((a * v0 ** (1.0 - g) + b) / b)


def reaching_time_bound(s0: float, tau: float, r: float, p: float, kn: float, epsilon: float = 0.0) -> float:
    """``T_r1`` of (31) for one channel: the time to reach the manifold ``s = 0``
    from ``s(0)`` (docs/semantics.md §13), Lemma 3.1 with ``a = 2 kn``,
    ``g = (r + p) / (2p)``, ``b = (τ^(−r/p) − ε) 2^g`` and ``V0 = s(0)²/2``.

    Parameters
    ----------
    s0 : float
        The manifold's initial value ``s(0)``.
    tau, r, p, kn : float
        The channel's FTSC gains (``controller.<group>.tau``, ``r``, ``p``, ``kn``).
    epsilon : float
        The bound ``ε`` of the lumped disturbance's effect in (31) (0: none).

    Returns
    -------
    float
        The bound (s); ``inf`` when ``τ^(−r/p) <= ε``.
    """
    a1 = 2.0 * kn
    a3 = (r + p) / (2.0 * p)
    a2 = (tau ** (-r / p) - epsilon) * 2.0**a3
    return lemma_time(a1, a2, a3, 0.5 * s0 * s0)


def manifold_time_bound(e0: float, alpha: float, beta: float, gamma: float) -> float:
    """``T_r2`` of (36) for one channel: the time to slide from ``e(0)`` to the
    origin on the manifold, Lemma 3.1 with ``a = 2α``, ``g = (γ + 1)/2``,
    ``b = β 2^g`` and ``V0 = e(0)²/2``.

    Parameters
    ----------
    e0 : float
        The error at the manifold's entry (the initial error ``e(0)``).
    alpha, beta, gamma : float
        The channel's FTSC gains (``controller.<group>.alpha``, ``beta``, ``gamma``).

    Returns
    -------
    float
        The bound (s).
    """
    b3 = (gamma + 1.0) / 2.0
    return lemma_time(2.0 * alpha, beta * 2.0**b3, b3, 0.5 * e0 * e0)


def entry_time(t: Any, y: Any, band: float) -> float:
    """The first sample time after which ``|y| <= band`` holds to the end.

    Parameters
    ----------
    t : array_like
        ``(n,)`` sample times (s).
    y : array_like
        ``(n,)`` samples (NaN counts as outside the band).
    band : float
        The band's half-width.

    Returns
    -------
    float
        That time; ``t[0]`` if it always holds, ``NaN`` if the last sample is
        outside the band.

    Raises
    ------
    ValueError
        When `t` and `y` are not 1-D arrays of the same, non-zero length.

    Examples
    --------
    >>> entry_time([0.0, 1.0, 2.0, 3.0], [1.0, 0.5, 0.01, 0.0], 0.1)
    2.0
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.abs(np.asarray(y, dtype=np.float64))
    if t.shape != y.shape or t.ndim != 1 or not t.size:
        raise ValueError("t and y must be 1-D arrays of the same, non-zero length")
    outside = ~(y <= band)  # NaN counts as outside
    if outside[-1]:
        return math.nan
    idx = np.flatnonzero(outside)
    return float(t[idx[-1] + 1]) if idx.size else float(t[0])


def ftsc_gains(scenario: Any) -> dict[str, dict[str, float]]:
    """The FTSC gains of a scenario.

    Parameters
    ----------
    scenario : Scenario or SimResult
        A scenario, or a result (its scenario is used).

    Returns
    -------
    dict
        ``{"position": {...}, "attitude": {...}}``, each with ``alpha``, ``beta``,
        ``gamma``, ``p``, ``r``, ``tau`` and ``kn``.

    Raises
    ------
    ValueError
        For another controller (the bounds are FTSC's).
    """
    sc = getattr(scenario, "scenario", scenario)
    kind = sc["controller.kind"]
    if kind != "ftsc":
        raise ValueError(f"the theory bounds are for the FTSC design; this scenario's controller is {kind!r}")
    return {
        g: {k: sc[f"controller.{g}.{k}"] for k in ("alpha", "beta", "gamma", "p", "r", "tau", "kn")}
        for g in ("position", "attitude")
    }


def _epsilon(epsilon: Any) -> list[float]:
    given = epsilon
    if isinstance(epsilon, Mapping):
        unknown = set(epsilon) - {"position", "attitude"}
        if unknown:
            raise ConfigError(f"epsilon keys are 'position' and 'attitude', not {sorted(unknown, key=str)}")
        # per group, then checked as six channels are
        epsilon = [epsilon.get(g, 0.0) for g in _GROUP]
    try:
        eps = np.broadcast_to(np.asarray(epsilon, dtype=np.float64), (6,))
    except (TypeError, ValueError):
        raise ConfigError(f"epsilon = {quote(given)}: must be a number, 6 numbers or a mapping by group") from None
    if np.any(eps < 0) or not np.all(np.isfinite(eps)):
        raise ConfigError(f"epsilon = {quote(given)}: must be finite and >= 0")
    return [float(v) for v in eps]


def _check_result(result: Any, fn: str) -> None:
    if not isinstance(result, SimResult):
        raise TypeError(
            f"theory.{fn}() takes a SimResult, not {type(result).__name__}: "
            f"simulate first, e.g. theory.{fn}(ftsc.simulate({result!r}))"
            if isinstance(result, str)
            else f"theory.{fn}() takes a SimResult (from ftsc.simulate), not {type(result).__name__}"
        )


def bound_rows(
    result: SimResult,
    epsilon: Any = 0.0,
    *,
    rel_band: float = 1e-3,
    abs_band: float = 1e-6,
    until: float | None = None,
) -> list[dict[str, Any]]:
    """:func:`settling_time_bound` as a plain list of six row dicts (x … ψ), each
    with a ``channel`` key.

    Parameters
    ----------
    result : SimResult
        An FTSC run; see :func:`settling_time_bound` for the other parameters.

    Returns
    -------
    list of dict
        ``[{"channel": "x", "s0": …, "T_r1": …, …}, …]``, one per channel.
    """
    _check_result(result, "bound_rows")
    gains = ftsc_gains(result)
    eps = _epsilon(epsilon)
    t = result.t
    s, e = result.sliding, result.error
    if until is not None:
        if isinstance(until, bool) or not isinstance(until, numbers.Real) or not until >= t[0]:
            raise ConfigError(f"until = {quote(until)}: must be a time of the run, >= {t[0]:g} s")
        keep = t <= until + 1e-9
        t, s, e = t[keep], s[keep], e[keep]
    rows = []
    for k, ch in enumerate(CHANNELS):
        g = gains[_GROUP[k]]
        s0, e0 = float(s[0, k]), float(e[0, k])
        tr1 = reaching_time_bound(s0, g["tau"], g["r"], g["p"], g["kn"], eps[k])
        tr2 = manifold_time_bound(e0, g["alpha"], g["beta"], g["gamma"])
        s_band = max(rel_band * abs(s0), abs_band)
        e_band = max(rel_band * abs(e0), abs_band)
        ts = entry_time(t, s[:, k], s_band)
        te = entry_time(t, e[:, k], e_band)
        rows.append(
            {
                "channel": ch,
                "s0": s0,
                "e0": e0,
                "T_r1": tr1,
                "T_r2": tr2,
                "T_r": tr1 + tr2,
                "t_s": ts,
                "t_e": te,
                "s_band": s_band,
                "e_band": e_band,
                "s_status": _status(ts, tr1),
                "e_status": _status(te, tr1 + tr2),
            }
        )
    return rows


def settling_time_bound(
    result: SimResult,
    epsilon: Any = 0.0,
    *,
    rel_band: float = 1e-3,
    abs_band: float = 1e-6,
    until: float | None = None,
) -> Table:
    """Theory bounds and simulated convergence times per channel.

    Parameters
    ----------
    result : SimResult
        An FTSC run (``ftsc.simulate(...)``); its first sample gives ``s(0)``, ``e(0)``.
    epsilon : float, sequence of 6 floats, or mapping
        The observer error bound ε of (29): a number, one per channel (x … ψ) or
        ``{"position": ε_p, "attitude": ε_a}``; default 0, which is exact without a
        DO and optimistic with one.
    rel_band, abs_band : float
        The bands of the simulated times (module docstring).
    until : float, optional
        Limits the simulated-time search to ``t <= until`` (e.g. the disturbance
        onset in Case II).

    Returns
    -------
    Table
        Indexed by channel (``x, y, z, phi, theta, psi``, index ``"channel"``),
        with columns ``s0, e0`` (initial values), ``T_r1, T_r2, T_r`` (bounds, s),
        ``t_s`` (simulated time |s| enters its band and stays), ``t_e`` (same for
        |e|), ``s_band, e_band`` and ``s_status, e_status``: ``"within bound"``,
        ``"exceeds bound"`` or ``"not settled"`` (``t_s`` vs ``T_r1``, ``t_e`` vs
        ``T_r``). ``attrs`` holds ``epsilon``, ``rel_band`` and ``abs_band``.

    Raises
    ------
    TypeError
        When `result` is not a :class:`ftsc.SimResult`.
    ValueError
        When the run's controller is not FTSC.
    """
    _check_result(result, "settling_time_bound")
    rows = bound_rows(result, epsilon, rel_band=rel_band, abs_band=abs_band, until=until)
    columns = {k: [r[k] for r in rows] for k in rows[0] if k != "channel"}
    attrs = {"epsilon": _epsilon(epsilon), "rel_band": rel_band, "abs_band": abs_band}
    return Table(columns, index=[r["channel"] for r in rows], index_name="channel", attrs=attrs)


def _status(sim: float, bound: float) -> str:
    if not math.isfinite(sim):
        return "not settled"
    return "within bound" if sim <= bound else "exceeds bound"
