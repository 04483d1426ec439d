"""Figures of the paper (Figs. 3–12) and a one-run overview, with matplotlib.

Every function takes one result, a list of results, or a dict
``{legend label: result}`` to overlay, and returns the
:class:`matplotlib.figure.Figure` (created with pyplot, so ``plt.show()`` shows
it; close it with ``plt.close(fig)`` when writing many). Legends name the runs —
by controller (``FTSC``, ``TSMC``, ``PID``, ``+ DO`` with an observer) when that
tells them apart, else by run name; pass ``labels=`` to choose.

=========================  =====================  =========================
function                   paper figure           panels
=========================  =====================  =========================
:func:`position`           Figs. 3, 8             x, y, z vs reference
:func:`attitude`           Figs. 4, 9             φ, θ, ψ vs reference
:func:`position_control`   Figs. 5, 10            Ux, Uy, Uz
:func:`attitude_control`   Figs. 6, 11            τx, τy, τz
:func:`trajectory`         Fig. 7                 3-D path
:func:`path`               —                      flown vs reference path: top view, 3-D
:func:`disturbance`        Fig. 12                d and its estimate D̂
:func:`convergence`        (theory, §13)          |s|, |e| with the bounds
:func:`overview`           —                      one run, four panels (six with
                                                  actuator dynamics: rotor speeds, tilt)
:func:`montecarlo`         —                      batch robustness: histograms, scatter
=========================  =====================  =========================

:func:`save` writes a figure as PNG (150 dpi by default) and/or vector PDF/SVG.
matplotlib is imported on first use, so ``import ftsc`` stays light. Labels and
units come from :mod:`ftsc.labels`; §13 is docs/semantics.md's.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import schema
from .labels import TEX_LABELS, TEX_SYMBOLS, TIME_LABEL, column_label, panel_label, run_labels
from .table import Table

__all__ = [
    "COLORS",
    "STYLE",
    "attitude",
    "attitude_control",
    "convergence",
    "disturbance",
    "montecarlo",
    "overview",
    "path",
    "position",
    "position_control",
    "save",
    "style",
    "trajectory",
]

#: Run colours (Okabe–Ito, colour-blind safe and distinct in greyscale print).
COLORS: tuple[str, ...] = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
#: Channel colours within one run (overview, convergence).
CHANNEL_COLORS: tuple[str, ...] = ("#0072B2", "#D55E00", "#009E73")
REFERENCE = {"color": "0.15", "linestyle": (0, (4, 2)), "linewidth": 1.0}

#: The rcParams every figure is built under.
STYLE: dict[str, Any] = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.3,
    "legend.frameon": False,
    "figure.dpi": 100,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,
    "agg.path.chunksize": 10000,
    "pdf.fonttype": 42,
    "svg.fonttype": "path",
    "svg.hashsalt": "ftsc",
}


def _math(signal: str) -> tuple[str, ...]:
    """The channel symbols of `signal` as inline math, for legends (``"$x$"``)."""
    return tuple(f"${s}$" for s in TEX_SYMBOLS[signal])


@contextlib.contextmanager
def style() -> Iterator[None]:
    """The package's plot style (:data:`STYLE`) as a context manager."""
    import matplotlib as mpl

    with mpl.rc_context(STYLE):
        yield


def _runs(results: Any, labels: Sequence[str] | None = None) -> list[tuple[str, Any]]:
    if isinstance(results, Mapping):
        runs = [(str(k), v) for k, v in results.items()]
    else:
        if hasattr(results, "scenario") and hasattr(results, "t"):
            results = [results]
        results = list(results)
        runs = list(zip(run_labels(results), results))
    if not runs:
        raise ValueError("nothing to plot: no results given")
    if labels is not None:
        labels = list(labels)
        if len(labels) != len(runs):
            raise ValueError(f"{len(labels)} labels for {len(runs)} runs")
        runs = [(lab, r) for lab, (_, r) in zip(labels, runs)]
    return runs


def _figure(nrows: int, ncols: int = 1, *, figsize: tuple[float, float], sharex: bool = True, **kw: Any):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=figsize, sharex=sharex, squeeze=False, layout="constrained", **kw)
    return fig, axes


def _time_window(ax: Any, runs: list[tuple[str, Any]], t_range: tuple[float, float] | None) -> None:
    if t_range is not None:
        ax.set_xlim(*t_range)
    else:
        ax.set_xlim(min(r.t[0] for _, r in runs), max(r.t[-1] for _, r in runs))


def _zorder(i: int, n: int) -> float:
    # the first run is drawn on top: a chattering baseline listed later stays underneath
    return 2.0 + (n - i) * 0.1


def _same(arrays: list[np.ndarray]) -> bool:
    a0 = arrays[0]
    return all(a.shape == a0.shape and np.array_equal(a, a0) for a in arrays[1:])


def _stack(
    runs: list[tuple[str, Any]],
    signal: str,
    labels: tuple[str, ...],
    *,
    ref: str | None,
    title: str | None,
    t_range: tuple[float, float] | None,
    figsize: tuple[float, float] | None,
):
    """Three stacked panels of ``signal[:, k]`` over time, one line per run, with
    the reference (``ref``) dashed: once in black if every run shares it, else per
    run, dashed in the run's colour."""
    with style():
        fig, axes = _figure(3, figsize=figsize or (6.4, 6.0))
        n = len(runs)
        for k in range(3):
            ax = axes[k, 0]
            for i, (lab, r) in enumerate(runs):
                ax.plot(r.t, getattr(r, signal)[:, k], color=COLORS[i % len(COLORS)], label=lab, zorder=_zorder(i, n))
            if ref is not None:
                refs = [getattr(r, ref)[:, k] for _, r in runs]
                times = [r.t for _, r in runs]
                if _same(refs) and _same(times):
                    ax.plot(runs[0][1].t, refs[0], label="reference", zorder=2.0 + n * 0.1 + 0.5, **REFERENCE)
                else:
                    for i, (lab, r) in enumerate(runs):
                        ax.plot(
                            r.t,
                            refs[i],
                            color=COLORS[i % len(COLORS)],
                            linestyle=REFERENCE["linestyle"],
                            linewidth=0.9,
                            alpha=0.8,
                            label=f"reference ({lab})",
                            zorder=_zorder(i, n) + 0.05,
                        )
            ax.set_ylabel(labels[k])
            _time_window(ax, runs, t_range)
        axes[-1, 0].set_xlabel(TIME_LABEL)
        _legend(fig, axes[0, 0])
        if title:
            fig.suptitle(title)
    return fig


def _legend(fig: Any, ax: Any, ncols: int | None = None) -> None:
    """One legend for the figure, below the panels (out of the data's way)."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=ncols or min(4, len(handles)))


def position(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Position tracking",
    t_range=None,
    figsize=None,
):
    """Position tracking, x, y, z against the reference (paper Figs. 3 and 8)."""
    return _stack(
        _runs(results, labels),
        "position",
        TEX_LABELS["position"],
        ref="position_ref",
        title=title,
        t_range=t_range,
        figsize=figsize,
    )


def attitude(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Attitude convergence",
    t_range=None,
    figsize=None,
):
    """Attitude φ, θ, ψ against the filtered attitude reference (paper Figs. 4 and 9).
    φ_d and θ_d come from each run's own position loop, so they are drawn per run."""
    return _stack(
        _runs(results, labels),
        "attitude",
        TEX_LABELS["attitude"],
        ref="attitude_ref",
        title=title,
        t_range=t_range,
        figsize=figsize,
    )


def position_control(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Position controller outputs",
    t_range=None,
    figsize=None,
):
    """The position controller's outputs Ux, Uy, Uz (paper Figs. 5 and 10)."""
    return _stack(
        _runs(results, labels),
        "virtual_control",
        TEX_LABELS["virtual_control"],
        ref=None,
        title=title,
        t_range=t_range,
        figsize=figsize,
    )


def attitude_control(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Attitude controller outputs",
    t_range=None,
    figsize=None,
):
    """The attitude controller's outputs τx, τy, τz (paper Figs. 6 and 11)."""
    return _stack(
        _runs(results, labels), "torque", TEX_LABELS["torque"], ref=None, title=title, t_range=t_range, figsize=figsize
    )


def trajectory(
    results: Any, labels: Sequence[str] | None = None, *, title: str | None = "3-D trajectory", figsize=None
):
    """The 3-D flight path of each run, with its start and the set-point (paper Fig. 7)."""
    runs = _runs(results, labels)
    import matplotlib.pyplot as plt

    with style():
        fig = plt.figure(figsize=figsize or (5.6, 5.0), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        n = len(runs)
        for i, (lab, r) in enumerate(runs):
            p = r.position
            ax.plot(p[:, 0], p[:, 1], p[:, 2], color=COLORS[i % len(COLORS)], label=lab, zorder=_zorder(i, n))
        starts = {tuple(np.round(r.position[0], 12)) for _, r in runs}
        for s in starts:
            ax.scatter(*s, color="0.15", marker="o", s=18, depthshade=False)
        moving = any(_moving_reference(r) for _, r in runs)
        if moving:
            # a trajectory reference: draw it, and call its last point what it is
            refs = [r.position_ref for _, r in runs]
            if _same(refs):
                ax.plot(*refs[0].T, label="reference", **REFERENCE)
            else:
                for i, (lab, r) in enumerate(runs):
                    ax.plot(
                        *r.position_ref.T,
                        color=COLORS[i % len(COLORS)],
                        linestyle=REFERENCE["linestyle"],
                        linewidth=0.9,
                        label=f"reference ({lab})",
                    )
        targets = {tuple(np.round(r.position_ref[-1], 12)) for _, r in runs}
        for k, tgt in enumerate(targets):
            ax.scatter(
                *tgt,
                color="0.15",
                marker="*",
                s=70,
                depthshade=False,
                label=("end of reference" if moving else "set-point") if k == 0 else None,
            )
        ax.set_xlabel(TEX_LABELS["position"][0])
        ax.set_ylabel(TEX_LABELS["position"][1])
        ax.set_zlabel(TEX_LABELS["position"][2])
        ax.legend(loc="upper left")
        if title:
            ax.set_title(title)
    return fig


def _moving_reference(result: Any) -> bool:
    """True when the position reference is not one point (a trajectory)."""
    return bool(np.any(np.ptp(result.position_ref, axis=0) > 0.0))


def _draw_path(ax: Any, runs: list[tuple[str, Any]], dims: tuple[int, ...], *, legend: bool) -> None:
    """Flown paths (solid, per run) and the reference (dashed) on a 2-D (x–y) or
    3-D axes, with the start (circle) and end (square) of each flown path and the
    reference's start (open circle) and end (star)."""
    n = len(runs)
    refs = [r.position_ref for _, r in runs]
    shared = _same(refs)
    for i, (lab, r) in enumerate(runs):
        c = COLORS[i % len(COLORS)]
        p = r.position
        ax.plot(*(p[:, d] for d in dims), color=c, label=lab, zorder=_zorder(i, n))
        if not shared:
            ax.plot(
                *(r.position_ref[:, d] for d in dims),
                color=c,
                linestyle=REFERENCE["linestyle"],
                linewidth=0.9,
                alpha=0.8,
                label=f"reference ({lab})",
                zorder=_zorder(i, n) + 0.05,
            )
    if shared:
        ax.plot(*(refs[0][:, d] for d in dims), label="reference", zorder=2.0 + n * 0.1 + 0.5, **REFERENCE)
    kw3 = {"depthshade": False} if len(dims) == 3 else {}
    for i, (_, r) in enumerate(runs):
        c = COLORS[i % len(COLORS)]
        first = i == 0
        ax.scatter(
            *(r.position[0, d] for d in dims),
            color=c,
            marker="o",
            s=28,
            zorder=5,
            label="start" if first else None,
            edgecolors="0.15",
            linewidths=0.6,
            **kw3,
        )
        ax.scatter(
            *(r.position[-1, d] for d in dims),
            color=c,
            marker="s",
            s=28,
            zorder=5,
            label=f"end, t = {r.t[-1]:g} s" if first else None,
            edgecolors="0.15",
            linewidths=0.6,
            **kw3,
        )
    for k, ref in enumerate(refs[:1] if shared else refs):
        ax.scatter(
            *(ref[0, d] for d in dims),
            facecolors="none",
            edgecolors="0.15",
            marker="o",
            s=60,
            zorder=4,
            label="reference start" if k == 0 else None,
            **kw3,
        )
        ax.scatter(
            *(ref[-1, d] for d in dims),
            color="0.15",
            marker="*",
            s=70,
            zorder=4,
            label="reference end" if k == 0 else None,
            **kw3,
        )
    names = TEX_LABELS["position"]
    ax.set_xlabel(names[dims[0]])
    ax.set_ylabel(names[dims[1]])
    if len(dims) == 3:
        ax.set_zlabel(names[dims[2]])
        from matplotlib.ticker import MaxNLocator

        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(5))
        # equal scales, so a circle looks round (a flat axis keeps a minimum height)
        spans = [
            max(np.ptp(np.concatenate([r.position[:, d] for _, r in runs] + [ref[:, d] for ref in refs])), 1e-9)
            for d in dims
        ]
        top = max(spans)
        ax.set_box_aspect([max(s, 0.25 * top) for s in spans])
        if spans[2] < 0.25 * top:
            ax.text2D(
                0.02, 0.98, "z scale exaggerated", transform=ax.transAxes, ha="left", va="top", fontsize=7, color="0.3"
            )
    else:
        ax.set_aspect("equal", adjustable="datalim")
    if legend:
        ax.legend(loc="best")


def path(
    results: Any,
    ax: Any = None,
    labels: Sequence[str] | None = None,
    *,
    view: str = "both",
    title: str | None = None,
    figsize=None,
):
    """The flown path against the reference path, for trajectory references
    (``helix``, ``figure8``, ``lissajous``, ``waypoints``): a top view (x–y, equal
    scales) and a 3-D view, flown paths solid, the reference dashed, starts as
    circles, ends as squares (reference: open circle and star). One or more runs.

    ``view`` is ``"both"`` (default), ``"top"`` or ``"3d"``. With `ax` (a 2-D axes
    for ``"top"``, a 3-D one for ``"3d"``) the view is drawn into it and its figure
    returned; the default title is the scenario name."""
    runs = _runs(results, labels)
    if view not in ("both", "top", "3d"):
        raise ValueError(f"view = {view!r}: use 'both', 'top' or '3d'")
    import matplotlib.pyplot as plt

    if title is None:
        names = dict.fromkeys(r.name for _, r in runs)
        title = f"Flown path vs reference — {', '.join(names)}"
    with style():
        if ax is not None:
            if view == "both":
                view = "3d" if getattr(ax, "name", "") == "3d" else "top"
            if (view == "3d") != (getattr(ax, "name", "") == "3d"):
                raise ValueError(f"view = {view!r} needs a {'3-D' if view == '3d' else '2-D'} axes")
            _draw_path(ax, runs, (0, 1, 2) if view == "3d" else (0, 1), legend=True)
            if title:
                ax.set_title(title)
            return ax.figure
        if view == "both":
            fig = plt.figure(figsize=figsize or (10.0, 4.8), layout="constrained")
            top = fig.add_subplot(1, 2, 1)
            d3 = fig.add_subplot(1, 2, 2, projection="3d")
            _draw_path(top, runs, (0, 1), legend=False)
            _draw_path(d3, runs, (0, 1, 2), legend=False)
            top.set_title("top view")
            d3.set_title("3-D view")
            handles, labs = top.get_legend_handles_labels()
            fig.legend(handles, labs, loc="outside lower center", ncols=min(6, len(handles)))
        else:
            fig = plt.figure(figsize=figsize or (5.6, 5.0), layout="constrained")
            a = fig.add_subplot(projection="3d" if view == "3d" else None)
            _draw_path(a, runs, (0, 1, 2) if view == "3d" else (0, 1), legend=True)
        if title:
            fig.suptitle(title)
    return fig


#: An attitude disturbance or estimate below this (rad/s²) is round-off, not shown.
_NEGLIGIBLE = 1e-9


def _has_observer(result: Any, group: str) -> bool:
    return bool(result.scenario[f"observer.{group}.enabled"])


def disturbance(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    channels: Sequence[int | str] | str = "auto",
    title: str | None = "Disturbance and its estimate",
    t_range=None,
    figsize=None,
):
    """The disturbance d (black, dashed) and each run's estimate D̂ (paper Fig. 12).

    Runs whose observer for a channel's group is off (D̂ ≡ 0) draw no estimate
    there. ``channels="auto"`` shows x, y, z plus any attitude channel with a
    non-zero disturbance or estimate; or give indices / names
    (``"x"``, …, ``"psi"``)."""
    runs = _runs(results, labels)
    names = schema.CHANNELS
    if channels == "auto":
        chans = [0, 1, 2] + [
            k
            for k in (3, 4, 5)
            if any(
                np.max(np.abs(r.disturbance[:, k])) > _NEGLIGIBLE
                or np.max(np.abs(r.disturbance_estimate[:, k])) > _NEGLIGIBLE
                for _, r in runs
            )
        ]
    else:
        chans = [names.index(c) if isinstance(c, str) else int(c) for c in channels]
    with style():
        fig, axes = _figure(len(chans), figsize=figsize or (6.4, 2.0 * len(chans)))
        n = len(runs)
        for row, k in enumerate(chans):
            ax = axes[row, 0]
            group = "position" if k < 3 else "attitude"
            ds = [r.disturbance[:, k] for _, r in runs]
            if _same(ds) and _same([r.t for _, r in runs]):
                ax.plot(runs[0][1].t, ds[0], label="disturbance $d$", zorder=2.0 + n * 0.1 + 0.5, **REFERENCE)
            else:
                for i, (lab, r) in enumerate(runs):
                    ax.plot(
                        r.t,
                        ds[i],
                        color=COLORS[i % len(COLORS)],
                        linestyle=REFERENCE["linestyle"],
                        linewidth=0.9,
                        label=f"$d$ ({lab})",
                    )
            for i, (lab, r) in enumerate(runs):
                if _has_observer(r, group):
                    ax.plot(
                        r.t,
                        r.disturbance_estimate[:, k],
                        color=COLORS[i % len(COLORS)],
                        label=rf"$\hat D$ ({lab})",
                        zorder=_zorder(i, n),
                    )
            ax.set_ylabel(TEX_LABELS["disturbance"][k])
            _time_window(ax, runs, t_range)
        axes[-1, 0].set_xlabel(TIME_LABEL)
        _legend(fig, axes[0, 0])
        if title:
            fig.suptitle(title)
    return fig


def convergence(result: Any, bounds: Any, *, title: str | None = None, figsize=None):
    """|s| and |e| of one FTSC run against the theory bounds.

    Parameters
    ----------
    result : SimResult
        The run.
    bounds : Table or list of dict
        Its bounds: :func:`ftsc.theory.settling_time_bound` (a Table) or
        :func:`ftsc.theory.bound_rows` (rows) of `result`. The figure draws what
        it is given; the theory module computes it.

    Returns
    -------
    matplotlib.figure.Figure
        |s| and |e| on a log scale, per group (position left, attitude right), the
        bounds of docs/semantics.md §13 as dashed vertical lines — T_r1 on the |s|
        panels, T_r = T_r1 + T_r2 on the |e| panels, a bound past the end of the
        run written at the right edge — and the simulated entry into the band as
        dots.
    """
    from matplotlib.lines import Line2D

    rows = bounds.rows() if isinstance(bounds, Table) else [dict(r) for r in bounds]
    if len(rows) != len(schema.CHANNELS):
        raise ValueError(f"bounds must have one row per channel ({len(schema.CHANNELS)}), not {len(rows)}")
    syms = TEX_SYMBOLS["position"] + TEX_SYMBOLS["attitude"]
    t_end = float(result.t[-1])
    with style():
        fig, axes = _figure(2, 2, figsize=figsize or (7.2, 5.4), sharey="row")
        for col in range(2):
            for rr, (signal, bcol, scol, bandcol, tag, bname) in enumerate(
                (
                    (result.sliding, "T_r1", "t_s", "s_band", "s", "T_{r1}"),
                    (result.error, "T_r", "t_e", "e_band", "e", "T_r"),
                )
            ):
                ax = axes[rr, col]
                off_scale: dict[float, list[str]] = {}
                for j in range(3):
                    k = 3 * col + j
                    c = CHANNEL_COLORS[j]
                    row = rows[k]
                    y = np.abs(signal[:, k])
                    sym = syms[k]
                    ax.semilogy(
                        result.t, np.where(y > 0, y, np.nan), color=c, label=f"${tag}_{{{sym}}}$", linewidth=1.0
                    )
                    tb = float(row[bcol])
                    if np.isfinite(tb) and tb <= t_end:
                        ax.axvline(tb, color=c, linestyle=(0, (4, 2)), linewidth=0.9)
                    else:
                        off_scale.setdefault(round(tb, 2), []).append(sym)
                    tsim = float(row[scol])
                    if np.isfinite(tsim):
                        ax.plot([tsim], [row[bandcol]], marker="o", color=c, markersize=4, linestyle="none")
                notes = [f"${bname}$ = {tb:.2f} s (${','.join(chs)}$)" for tb, chs in off_scale.items()]
                if notes:
                    ax.text(
                        0.98,
                        0.04,
                        "beyond the run:\n" + "\n".join(notes),
                        transform=ax.transAxes,
                        ha="right",
                        va="bottom",
                        fontsize=7,
                    )
                ax.set_xlim(result.t[0], t_end)
                ax.legend(loc="upper right", ncols=3)
        for col, grp in enumerate(("position", "attitude")):
            axes[0, col].set_title(f"{grp} group")
            axes[1, col].set_xlabel(TIME_LABEL)
        axes[0, 0].set_ylabel(r"$|s|$")
        axes[1, 0].set_ylabel(f"$|e|$ [{schema.UNITS['position'][0]}] or [{schema.UNITS['attitude'][0]}]")
        key = [
            Line2D(
                [],
                [],
                color="0.2",
                linestyle=(0, (4, 2)),
                linewidth=0.9,
                label=r"theory bound ($T_{r1}$ for $|s|$, $T_r$ for $|e|$)",
            ),
            Line2D(
                [],
                [],
                color="0.2",
                marker="o",
                markersize=4,
                linestyle="none",
                label="simulated: enters the band and stays",
            ),
        ]
        fig.legend(handles=key, loc="outside lower center", ncols=2)
        fig.suptitle(title or f"Convergence vs. theory bounds ({result.name})")
    return fig


def _has_actuator_dynamics(result: Any) -> bool:
    sc = result.scenario
    return bool(sc["plant.model"] == "rigid-body" or sc["actuators.saturation"] or sc["actuators.time_constant"] > 0)


def overview(result: Any, *, title: str | None = None, t_range=None, figsize=None, actuators: bool | None = None):
    """One run in four panels: position vs reference, attitude vs reference,
    virtual control (Ux, Uy, Uz) and torques (τx, τy, τz). ``SimResult.plot()``.

    When the yaw turns through more than π and several times further than roll
    and pitch (e.g. a helix with the nose along the path), ψ goes on its own
    right-hand axis so φ and θ stay readable. With ``actuators`` (default: for the
    rigid-body plant, saturation or motor lag) a third row shows the four rotor
    speeds with the saturation limits, and the tilt angle
    ``arccos(cos φ cos θ)`` of the thrust axis from vertical."""
    r = result
    extra = _has_actuator_dynamics(r) if actuators is None else bool(actuators)
    with style():
        fig, axes = _figure(3 if extra else 2, 2, figsize=figsize or ((9.0, 7.8) if extra else (9.0, 5.6)))
        panels = (
            (axes[0, 0], "position", "position_ref"),
            (axes[0, 1], "attitude", "attitude_ref"),
            (axes[1, 0], "virtual_control", None),
            (axes[1, 1], "torque", None),
        )
        psi_span = float(np.ptp(r.attitude[:, 2])) if len(r) else 0.0
        tilt_span = float(max(np.ptp(r.attitude[:, 0]), np.ptp(r.attitude[:, 1]))) if len(r) else 0.0
        split_yaw = psi_span > np.pi and psi_span > 4.0 * tilt_span
        yaw_ax = None
        for ax, signal, ref_signal in panels:
            y = getattr(r, signal)
            ref = getattr(r, ref_signal) if ref_signal else None
            syms = _math(signal)
            for k in range(3):
                c = CHANNEL_COLORS[k]
                target = ax
                if split_yaw and ax is axes[0, 1] and k == 2:
                    yaw_ax = yaw_ax or ax.twinx()
                    target = yaw_ax
                target.plot(r.t, y[:, k], color=c, label=syms[k], linewidth=1.1)
                if ref is not None:
                    target.plot(r.t, ref[:, k], color=c, linestyle=(0, (4, 2)), linewidth=0.9, alpha=0.8)
            ax.set_ylabel(panel_label(signal))
            ax.legend(loc="best", ncols=3)
        if yaw_ax is not None:
            phi, theta, _ = _math("attitude")
            axes[0, 1].set_ylabel(f"{phi}, {theta} [{schema.UNITS['attitude'][0]}]")
            yaw_ax.set_ylabel(f"{TEX_LABELS['attitude'][2]} (right axis)", color=CHANNEL_COLORS[2])
            yaw_ax.tick_params(axis="y", colors=CHANNEL_COLORS[2])
            yaw_ax.spines["right"].set_visible(True)
            yaw_ax.grid(False)
            h1, l1 = axes[0, 1].get_legend_handles_labels()
            h2, l2 = yaw_ax.get_legend_handles_labels()
            axes[0, 1].legend(h1 + h2, l1 + l2, loc="upper center", ncols=3)
        axes[0, 0].plot([], [], color="0.3", linestyle=(0, (4, 2)), linewidth=0.9, label="reference (dashed)")
        axes[0, 0].legend(loc="best", ncols=2)
        if extra:
            sc = r.scenario
            ax = axes[2, 0]
            for k in range(4):
                ax.plot(r.t, r.rotor_speed[:, k], color=COLORS[k], label=_math("rotor_speed")[k], linewidth=1.0)
            if sc["actuators.saturation"]:
                for lim in (sc["actuators.omega_min"], sc["actuators.omega_max"]):
                    ax.axhline(lim, color="0.3", linestyle=(0, (1, 2)), linewidth=0.9)
                lo, hi = float(np.min(r.rotor_speed)), float(np.max(r.rotor_speed))
                pad = 0.15 * max(hi - lo, 1.0)
                ax.set_ylim(min(lo, sc["actuators.omega_min"]) - pad, max(hi, sc["actuators.omega_max"]) + pad)
                ax.plot([], [], color="0.3", linestyle=(0, (1, 2)), linewidth=0.9, label="limits")
            ax.set_ylabel(panel_label("rotor_speed"))
            ax.legend(loc="best", ncols=5)
            ax = axes[2, 1]
            tilt = np.degrees(np.arccos(np.clip(np.cos(r.attitude[:, 0]) * np.cos(r.attitude[:, 1]), -1.0, 1.0)))
            ax.plot(r.t, tilt, color="0.2", linewidth=1.0, label="tilt")
            ax.set_ylim(bottom=0.0)
            ax.set_ylabel("tilt from vertical [deg]")
        for row in axes:
            for ax in row:
                if t_range is not None:
                    ax.set_xlim(*t_range)
                else:
                    ax.set_xlim(r.t[0], r.t[-1])
        for ax in axes[-1]:
            ax.set_xlabel(TIME_LABEL)
        status = "" if r.success else f" — {r.message}"
        fig.suptitle(title or f"{r.name}{status}")
    return fig


def montecarlo(
    result: Any,
    metrics: Sequence[str] = ("IAE.x", "IAE.y", "IAE.z"),
    against: str | None = None,
    *,
    bins: int = 40,
    title: str | None = None,
    figsize=None,
):
    """Robustness of a Monte Carlo batch (:class:`ftsc.MonteCarloResult`): a
    histogram of each metric column over the successful runs and, with `against`
    (a varied field path), each metric against that field, failed runs marked."""
    metrics = list(metrics)
    ok = result.ok
    rows = 2 if against else 1
    with style():
        fig, axes = _figure(rows, len(metrics), figsize=figsize or (3.6 * len(metrics), 3.0 * rows), sharex=False)
        for j, m in enumerate(metrics):
            x = result[m][ok]
            x = x[np.isfinite(x)]
            ax = axes[0, j]
            ax.hist(x, bins=bins, color=CHANNEL_COLORS[j % len(CHANNEL_COLORS)], alpha=0.85)
            ax.set_xlabel(column_label(m, tex_units=True))
            ax.set_ylabel("runs")
            if against:
                ax = axes[1, j]
                ax.scatter(
                    result[against][ok],
                    result[m][ok],
                    s=6,
                    color=CHANNEL_COLORS[j % len(CHANNEL_COLORS)],
                    label=schema.OK,
                )
                bad = ~ok
                if np.any(bad):
                    lo = np.nanmin(result[m][ok]) if np.any(ok) else 0.0
                    ax.scatter(
                        result[against][bad],
                        np.full(int(bad.sum()), lo),
                        marker="x",
                        s=14,
                        color="0.2",
                        label=f"failed ({int(bad.sum())})",
                    )
                ax.set_xlabel(column_label(against, tex_units=True))
                ax.set_ylabel(column_label(m, tex_units=True))
                ax.legend(loc="best")
        fig.suptitle(
            title or f"{result.scenario.name}: {len(result)} runs, seed {result.seed}, {result.failure_rate:.1%} failed"
        )
    return fig


def save(
    fig: Any, path: str | os.PathLike[str], formats: Sequence[str] | str | None = None, dpi: int = 150
) -> list[Path]:
    """Writes `fig` to `path`; with `formats` (e.g. ``("png", "pdf", "svg")``) once
    per format, replacing the suffix of `path`. PNG at `dpi` (150 by default);
    PDF and SVG are vector. Returns the paths written."""
    p = Path(path)
    if formats is None:
        formats = [p.suffix.lstrip(".") or "png"]
    elif isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    out = []
    with style():
        for fmt in formats:
            fmt = fmt.lower().lstrip(".")
            if fmt not in ("png", "pdf", "svg"):
                raise ValueError(f"unsupported figure format {fmt!r} (png, pdf, svg)")
            target = p.with_suffix("." + fmt)
            target.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(target, dpi=dpi, format=fmt, metadata=_metadata(fmt))
            out.append(target)
    return out


def _metadata(fmt: str) -> dict[str, Any]:
    # reproducible files: no creation date, so re-running gives the same bytes
    if fmt == "png":
        return {"Software": None}
    if fmt == "pdf":
        return {"CreationDate": None, "Producer": None}
    if fmt == "svg":
        return {"Date": None}
    return {}
