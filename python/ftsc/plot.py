"""Figures of the paper (Figs. 3–12) and a one-run overview, with matplotlib.

Every function takes one result, a list of results, or a dict
``{legend label: result}`` to overlay, and returns the
:class:`matplotlib.figure.Figure` (created with pyplot, so ``plt.show()`` shows
it; close it with ``plt.close(fig)`` when writing many). Legends name the runs —
by controller (``FTSC``, ``TSMC``, ``PID``, ``+ DO`` with an observer) when that
tells them apart, else by run name; pass ``labels=`` to choose.

Every figure also draws where you say: ``fig=`` an empty Figure or SubFigure
(``fig.subfigures()``) to make its panels in, or ``ax=`` the axes to draw into
(three for the stacked figures, a 2 × 2 grid for the overview, …; the title and
the legend then go into the first). It returns the figure it drew on. A wrong
number or kind of axes is a :class:`ftsc.ConfigError` saying what is needed.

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

:func:`animate` writes a GIF (or an MP4 with ffmpeg) of the vehicle flying its path.
:func:`save` writes a figure as PNG (150 dpi by default) and/or vector PDF/SVG.
matplotlib is imported on first use, so ``import ftsc`` stays light. Labels and
units come from :mod:`ftsc.labels`; §13 is docs/semantics.md's.
"""

from __future__ import annotations

import contextlib
import math
import numbers
import os
import stat
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import schema
from .errors import ConfigError, did_you_mean, quote
from .labels import TEX_LABELS, TEX_SYMBOLS, TIME_LABEL, column_label, panel_label, run_labels
from .table import Table

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    from matplotlib.figure import Figure

__all__ = [
    "ANIMATION_VIEWS",
    "COLORS",
    "STYLE",
    "animate",
    "attitude",
    "attitude_control",
    "convergence",
    "disturbance",
    "frame_times",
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


def _one_run(result: Any, what: str) -> None:
    """A figure of one run is given one run (a list's error would name no argument)."""
    if not (hasattr(result, "scenario") and hasattr(result, "t")):
        raise ConfigError(
            f"{what}: result is a {type(result).__name__}: must be one run (a SimResult); "
            "position(), attitude() and the other overlays take several"
        )


@contextlib.contextmanager
def style() -> Iterator[None]:
    """The package's plot style (:data:`STYLE`) as a context manager.

    Yields
    ------
    None
        Figures made inside take the style's rcParams.
    """
    import matplotlib as mpl

    # matplotlib's stubs take only dict[Literal[<rcParams key>], Any]; STYLE's keys are all rcParams keys
    with mpl.rc_context(STYLE):  # type: ignore[arg-type]
        try:
            yield
        finally:
            # Jupyter's inline backend switches interactive mode on at the first
            # pyplot figure; rc_context would switch it back off on exit, and every
            # later figure of the notebook would not be shown
            interactive = mpl.is_interactive()
    mpl.interactive(interactive)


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


class _Canvas:
    """Where a figure function draws: a new pyplot figure (``own``), panels made in
    the user's `fig` (a Figure or SubFigure, ``own`` too: its title and legend are
    ours), or the user's `ax` (not ``own``: the title and legend go into the
    first panel, the rest of the figure is left alone)."""

    def __init__(self, fig: Any, axes: np.ndarray, own: bool):
        self.fig, self.axes, self.own = fig, axes, own

    def legend(self, ax: Any, max_cols: int = 4, **kw: Any) -> None:
        """One legend from `ax`'s lines (or the given ``handles``): below the
        panels on a figure of ours, else inside `ax`."""
        if "handles" in kw:
            handles = kw.pop("handles")
            labels = [h.get_label() for h in handles]
        else:
            handles, labels = ax.get_legend_handles_labels()
        if not handles:
            return
        if self.own:
            outside = _constrained(self.fig)
            loc = "outside lower center" if outside else "lower center"
            self.fig.legend(handles, labels, loc=loc, ncols=min(max_cols, len(handles)))
        else:
            previous = ax.get_legend()
            if previous is not None:  # keep the panel's own legend beside this one
                ax.add_artist(previous)
            ax.legend(handles, labels, loc="best", ncols=min(2, len(handles)))

    def title(self, text: str | None) -> None:
        """The figure's title, or the first panel's when drawing into `ax`."""
        if not text:
            return
        if self.own:
            self.fig.suptitle(text)
        else:
            first = self.axes.flat[0]
            old = first.get_title()
            first.set_title(f"{text}\n{old}" if old else text)


def _constrained(fig: Any) -> bool:
    engine = fig.get_layout_engine()
    return engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine"


def _new_figure(fig: Any, figsize: tuple[float, float]) -> Any:
    """`fig` if given (an empty Figure without a layout engine gets the
    constrained one, as ours have), else a new pyplot figure of `figsize`."""
    if fig is None:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=figsize, layout="constrained")
    _check_figure(fig)
    if hasattr(fig, "set_layout_engine") and fig.get_layout_engine() is None and not fig.axes:
        fig.set_layout_engine("constrained")
    return fig


def _check_figure(fig: Any) -> None:
    from matplotlib.figure import FigureBase

    if not isinstance(fig, FigureBase):
        raise ConfigError(
            f"fig = {quote(fig)}: must be a matplotlib Figure or SubFigure (plt.figure(), fig.subfigures())"
        )


def _given_axes(ax: Any, shape: tuple[int, int], what: str) -> np.ndarray:
    """`ax` (one Axes, or a sequence / array of them) as an array of `shape`,
    else a :class:`ConfigError` saying how many `what` needs."""
    from matplotlib.axes import Axes

    flat = [ax] if isinstance(ax, Axes) else list(np.asarray(ax, dtype=object).flat)
    need = shape[0] * shape[1]
    if not all(isinstance(a, Axes) for a in flat):
        raise ConfigError(f"ax = {quote(ax)}: must be matplotlib Axes ({need} for {what})")
    if len(flat) != need:
        layout = f"{shape[0]} × {shape[1]}" if shape[1] > 1 else f"{shape[0]}"
        raise ConfigError(f"ax: {len(flat)} axes given, {what} draws {layout} panels: give {need} (or use fig=)")
    figures = {id(a.figure) for a in flat}
    if len(figures) != 1:
        raise ConfigError("ax: the axes must all be in one figure")
    return np.array(flat, dtype=object).reshape(shape)


def _figure(
    nrows: int,
    ncols: int = 1,
    *,
    figsize: tuple[float, float],
    sharex: bool = True,
    fig: Any = None,
    ax: Any = None,
    what: str = "this figure",
    **kw: Any,
):
    """The :class:`_Canvas` of an ``nrows × ncols`` grid of panels: the given `ax`,
    new panels in `fig`, or a new figure."""
    if ax is not None:
        axes = _given_axes(ax, (nrows, ncols), what)
        if fig is not None and axes.flat[0].figure is not fig:
            raise ConfigError("fig and ax: the axes are not in that figure (give one of the two)")
        return _Canvas(axes.flat[0].figure, axes, own=False)
    if fig is not None:
        fig = _new_figure(fig, figsize)
        axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False, **kw)
        return _Canvas(fig, axes, own=True)
    import matplotlib.pyplot as plt

    new, axes = plt.subplots(nrows, ncols, figsize=figsize, sharex=sharex, squeeze=False, layout="constrained", **kw)
    return _Canvas(new, axes, own=True)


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
    fig: Any = None,
    ax: Any = None,
    what: str = "",
):
    """Three stacked panels of ``signal[:, k]`` over time, one line per run, with
    the reference (``ref``) dashed: once in black if every run shares it, else per
    run, dashed in the run's colour."""
    with style():
        canvas = _figure(3, figsize=figsize or (6.4, 6.0), fig=fig, ax=ax, what=what)
        axes = canvas.axes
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
        canvas.legend(axes[0, 0])
        canvas.title(title)
    return canvas.fig


def position(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Position tracking",
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """Position tracking, x, y, z against the reference (paper Figs. 3 and 8).

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run (default: by controller, else by run name).
    title : str or None
        The figure's title (None: none).
    t_range : (float, float), optional
        The time window shown (default: the whole runs).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the three panels in this (empty) figure instead of a new one.
    ax : sequence of 3 matplotlib Axes, optional
        Draw into these panels (top to bottom); the title and the legend then go
        into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (the one of `ax`, or `fig`: a ``SubFigure`` when it is one).

    Raises
    ------
    ConfigError
        When `ax` is not 3 axes of one figure or `fig` is not a figure.
    ValueError
        When no results are given or `labels` does not match them.
    """
    return _stack(
        _runs(results, labels),
        "position",
        TEX_LABELS["position"],
        ref="position_ref",
        title=title,
        t_range=t_range,
        figsize=figsize,
        fig=fig,
        ax=ax,
        what="position()",
    )


def attitude(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Attitude convergence",
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """Attitude φ, θ, ψ against the filtered attitude reference (paper Figs. 4 and 9).

    φ_d and θ_d come from each run's own position loop, so they are drawn per run.

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run (default: by controller, else by run name).
    title : str or None
        The figure's title (None: none).
    t_range : (float, float), optional
        The time window shown (default: the whole runs).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the three panels in this (empty) figure instead of a new one.
    ax : sequence of 3 matplotlib Axes, optional
        Draw into these panels (top to bottom); the title and the legend then go
        into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (the one of `ax`, or `fig`: a ``SubFigure`` when it is one).

    Raises
    ------
    ConfigError
        When `ax` is not 3 axes of one figure or `fig` is not a figure.
    ValueError
        When no results are given or `labels` does not match them.
    """
    return _stack(
        _runs(results, labels),
        "attitude",
        TEX_LABELS["attitude"],
        ref="attitude_ref",
        title=title,
        t_range=t_range,
        figsize=figsize,
        fig=fig,
        ax=ax,
        what="attitude()",
    )


def position_control(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Position controller outputs",
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """The position controller's outputs Ux, Uy, Uz (paper Figs. 5 and 10).

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run (default: by controller, else by run name).
    title : str or None
        The figure's title (None: none).
    t_range : (float, float), optional
        The time window shown (default: the whole runs).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the three panels in this (empty) figure instead of a new one.
    ax : sequence of 3 matplotlib Axes, optional
        Draw into these panels (top to bottom); the title and the legend then go
        into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (the one of `ax`, or `fig`: a ``SubFigure`` when it is one).

    Raises
    ------
    ConfigError
        When `ax` is not 3 axes of one figure or `fig` is not a figure.
    ValueError
        When no results are given or `labels` does not match them.
    """
    return _stack(
        _runs(results, labels),
        "virtual_control",
        TEX_LABELS["virtual_control"],
        ref=None,
        title=title,
        t_range=t_range,
        figsize=figsize,
        fig=fig,
        ax=ax,
        what="position_control()",
    )


def attitude_control(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "Attitude controller outputs",
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """The attitude controller's outputs τx, τy, τz (paper Figs. 6 and 11).

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run (default: by controller, else by run name).
    title : str or None
        The figure's title (None: none).
    t_range : (float, float), optional
        The time window shown (default: the whole runs).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the three panels in this (empty) figure instead of a new one.
    ax : sequence of 3 matplotlib Axes, optional
        Draw into these panels (top to bottom); the title and the legend then go
        into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (the one of `ax`, or `fig`: a ``SubFigure`` when it is one).

    Raises
    ------
    ConfigError
        When `ax` is not 3 axes of one figure or `fig` is not a figure.
    ValueError
        When no results are given or `labels` does not match them.
    """
    return _stack(
        _runs(results, labels),
        "torque",
        TEX_LABELS["torque"],
        ref=None,
        title=title,
        t_range=t_range,
        figsize=figsize,
        fig=fig,
        ax=ax,
        what="attitude_control()",
    )


def trajectory(
    results: Any,
    labels: Sequence[str] | None = None,
    *,
    title: str | None = "3-D trajectory",
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """The 3-D flight path of each run, with its start and the set-point (paper Fig. 7).

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run.
    title : str or None
        The axes' title.
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Add the 3-D axes to this figure instead of a new one.
    ax : matplotlib 3-D Axes, optional
        Draw into this axes (made with ``projection="3d"``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ConfigError
        When `ax` is not one 3-D axes or `fig` is not a figure.
    """
    runs = _runs(results, labels)
    with style():
        fig, ax = _axes3d(fig, ax, figsize or (5.6, 5.0), "trajectory()")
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


def _axes3d(fig: Any, ax: Any, figsize: tuple[float, float], what: str) -> tuple[Any, Any]:
    """The figure and the one 3-D axes to draw on: the given `ax`, a new one in
    `fig`, or a new figure's."""
    if ax is not None:
        (a,) = _given_axes(ax, (1, 1), what).flat
        if getattr(a, "name", "") != "3d":
            raise ConfigError(f"ax: {what} draws in 3-D: give an axes made with projection='3d'")
        if fig is not None and a.figure is not fig:
            raise ConfigError("fig and ax: the axes is not in that figure (give one of the two)")
        return a.figure, a
    fig = _new_figure(fig, figsize)
    return fig, fig.add_subplot(projection="3d")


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
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
) -> Figure:
    """The flown path against the reference path, for trajectory references
    (``helix``, ``figure8``, ``lissajous``, ``waypoints``): a top view (x–y, equal
    scales) and a 3-D view, flown paths solid, the reference dashed, starts as
    circles, ends as squares (reference: open circle and star). One or more runs.

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    ax : matplotlib Axes, optional
        Draw one view into it: a 2-D axes takes the top view, a 3-D one
        (``projection="3d"``) the 3-D view.
    labels : sequence of str, optional
        Legend labels, one per run.
    view : {"both", "top", "3d"}
        Which views.
    title : str, optional
        The title (default: the scenario names); the axes' with `ax`, else the figure's.
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the views in this (empty) figure instead of a new one.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ConfigError
        When `view` is none of the three, or `ax` is not one axes of the view's kind.
    """
    runs = _runs(results, labels)
    if view not in ("both", "top", "3d"):
        raise ConfigError(f"view = {quote(view)}: use 'both', 'top' or '3d'")
    if title is None:
        names = dict.fromkeys(r.name for _, r in runs)
        title = f"Flown path vs reference — {', '.join(names)}"
    with style():
        if ax is not None:
            (ax,) = _given_axes(ax, (1, 1), "path()").flat
            if fig is not None and ax.figure is not fig:
                raise ConfigError("fig and ax: the axes is not in that figure (give one of the two)")
            if view == "both":
                view = "3d" if getattr(ax, "name", "") == "3d" else "top"
            if (view == "3d") != (getattr(ax, "name", "") == "3d"):
                raise ConfigError(f"ax: view = {view!r} needs a {'3-D' if view == '3d' else '2-D'} axes")
            _draw_path(ax, runs, (0, 1, 2) if view == "3d" else (0, 1), legend=True)
            if title:
                ax.set_title(title)
            return ax.figure
        if view == "both":
            fig = _new_figure(fig, figsize or (10.0, 4.8))
            top = fig.add_subplot(1, 2, 1)
            d3 = fig.add_subplot(1, 2, 2, projection="3d")
            _draw_path(top, runs, (0, 1), legend=False)
            _draw_path(d3, runs, (0, 1, 2), legend=False)
            top.set_title("top view")
            d3.set_title("3-D view")
            _Canvas(fig, np.array([[top, d3]], dtype=object), own=True).legend(top, max_cols=6)
        else:
            fig = _new_figure(fig, figsize or (5.6, 5.0))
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
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """The disturbance d (black, dashed) and each run's estimate D̂ (paper Fig. 12).

    Runs whose observer for a channel's group is off (D̂ ≡ 0) draw no estimate
    there.

    Parameters
    ----------
    results : SimResult, sequence of SimResult or dict of str to SimResult
        The runs to overlay; a dict's keys are their legend labels.
    labels : sequence of str, optional
        Legend labels, one per run.
    channels : "auto" or sequence of int or str
        ``"auto"`` shows x, y, z plus any attitude channel with a non-zero
        disturbance or estimate; or give indices / names (``"x"``, …, ``"psi"``).
    title : str or None
        The figure's title.
    t_range : (float, float), optional
        The time window shown.
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the panels in this (empty) figure instead of a new one.
    ax : sequence of matplotlib Axes, optional
        One axes per channel shown, top to bottom; the title and the legend then
        go into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ConfigError
        When `ax` does not hold one axes per channel shown.
    """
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
        canvas = _figure(len(chans), figsize=figsize or (6.4, 2.0 * len(chans)), fig=fig, ax=ax, what="disturbance()")
        axes = canvas.axes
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
        canvas.legend(axes[0, 0])
        canvas.title(title)
    return canvas.fig


def convergence(
    result: Any,
    bounds: Any,
    *,
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """|s| and |e| of one FTSC run against the theory bounds.

    Each bound is a dashed line in its channel's colour; one that channels of
    a panel share (``T_r1`` of x, y, z with equal gains) is one grey line.

    Parameters
    ----------
    result : SimResult
        The run.
    bounds : Table or list of dict
        Its bounds: :func:`ftsc.theory.settling_time_bound` (a Table) or
        :func:`ftsc.theory.bound_rows` (rows) of `result`. The figure draws what
        it is given; the theory module computes it.
    title : str, optional
        The figure's title (default: names the run).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the four panels in this (empty) figure instead of a new one.
    ax : 2 × 2 matplotlib Axes, optional
        Draw into these (rows |s|, |e|; columns position, attitude); the key and
        the title then go into the first.

    Returns
    -------
    matplotlib.figure.Figure
        |s| and |e| on a log scale, per group (position left, attitude right), the
        bounds of docs/semantics.md §13 as dashed vertical lines — T_r1 on the |s|
        panels, T_r = T_r1 + T_r2 on the |e| panels, a bound past the end of the
        run written at the right edge — and the simulated entry into the band as
        dots.

    Raises
    ------
    ValueError
        When `bounds` does not have one row per channel.
    ConfigError
        When `ax` is not 2 × 2 axes of one figure.
    """
    _one_run(result, "convergence()")
    from matplotlib.lines import Line2D

    rows = bounds.rows() if isinstance(bounds, Table) else [dict(r) for r in bounds]
    if len(rows) != len(schema.CHANNELS):
        raise ValueError(f"bounds must have one row per channel ({len(schema.CHANNELS)}), not {len(rows)}")
    syms = TEX_SYMBOLS["position"] + TEX_SYMBOLS["attitude"]
    t_end = float(result.t[-1])
    with style():
        canvas = _figure(2, 2, figsize=figsize or (7.2, 5.4), sharey="row", fig=fig, ax=ax, what="convergence()")
        axes = canvas.axes
        for col in range(2):
            for rr, (signal, bcol, scol, bandcol, tag, bname) in enumerate(
                (
                    (result.sliding, "T_r1", "t_s", "s_band", "s", "T_{r1}"),
                    (result.error, "T_r", "t_e", "e_band", "e", "T_r"),
                )
            ):
                ax = axes[rr, col]
                off_scale: dict[float, list[str]] = {}
                # a bound two channels share is drawn once, in grey: in a channel's
                # colour the last drawn would hide the others (T_r1 of x, y, z)
                panel = [float(rows[3 * col + j][bcol]) for j in range(3)]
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
                        if panel.count(tb) == 1:
                            ax.axvline(tb, color=c, linestyle=(0, (4, 2)), linewidth=0.9)
                        elif panel.index(tb) == j:
                            ax.axvline(tb, color="0.2", linestyle=(0, (4, 2)), linewidth=0.9)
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
        canvas.legend(axes[0, 0], max_cols=2, handles=key)
        canvas.title(title or f"Convergence vs. theory bounds ({result.name})")
    return canvas.fig


def _has_actuator_dynamics(result: Any) -> bool:
    sc = result.scenario
    return bool(sc["plant.model"] == "rigid-body" or sc["actuators.saturation"] or sc["actuators.time_constant"] > 0)


def overview(
    result: Any,
    *,
    title: str | None = None,
    t_range: tuple[float, float] | None = None,
    figsize: tuple[float, float] | None = None,
    actuators: bool | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """One run in four panels: position vs reference, attitude vs reference,
    virtual control (Ux, Uy, Uz) and torques (τx, τy, τz). ``SimResult.plot()``.

    When the yaw turns through more than π and several times further than roll
    and pitch (e.g. a helix with the nose along the path), ψ goes on its own
    right-hand axis so φ and θ stay readable.

    Parameters
    ----------
    result : SimResult
        The run.
    title : str, optional
        The figure's title (default: the run's name, and why it failed).
    t_range : (float, float), optional
        The time window shown.
    figsize : (float, float), optional
        Size of a new figure, inches.
    actuators : bool, optional
        A third row: the four rotor speeds with the saturation limits, and the
        tilt angle ``arccos(cos φ cos θ)`` of the thrust axis from vertical
        (default: for the rigid-body plant, saturation or motor lag; with `ax`,
        when it holds six axes).
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the panels in this (empty) figure instead of a new one.
    ax : 2 × 2 (or 3 × 2) matplotlib Axes, optional
        Draw into these, row by row; the title then goes into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ConfigError
        When `ax` does not hold four (six with `actuators`) axes of one figure.
    """
    _one_run(result, "overview()")
    r = result
    if actuators is None and ax is not None:
        extra = len(list(np.asarray(ax, dtype=object).flat)) == 6
    else:
        extra = _has_actuator_dynamics(r) if actuators is None else bool(actuators)
    with style():
        canvas = _figure(
            3 if extra else 2,
            2,
            figsize=figsize or ((9.0, 7.8) if extra else (9.0, 5.6)),
            fig=fig,
            ax=ax,
            what="overview()" + (" with actuators" if extra else ""),
        )
        axes = canvas.axes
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
        canvas.title(title or f"{r.name}{status}")
    return canvas.fig


def montecarlo(
    result: Any,
    metrics: str | Sequence[str] = ("IAE.x", "IAE.y", "IAE.z"),
    against: str | None = None,
    *,
    bins: int = 40,
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    fig: Any = None,
    ax: Any = None,
) -> Figure:
    """Robustness of a Monte Carlo batch: a histogram of each metric column over
    the successful runs and, with `against` (a varied field path), each metric
    against that field, failed runs marked. ``MonteCarloResult.plot()``.

    Parameters
    ----------
    result : MonteCarloResult
        The batch.
    metrics : str or sequence of str
        Metric columns (``"IAE.x"``, ``"settling_time.z"``, …), one column of panels
        each; one name alone is one column.
    against : str, optional
        A varied field path: adds a row of scatter plots of each metric against it.
    bins : int
        Histogram bins.
    title : str, optional
        The figure's title (default: the scenario, the runs, the seed, the failure rate).
    figsize : (float, float), optional
        Size of a new figure, inches.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw the panels in this (empty) figure instead of a new one.
    ax : matplotlib Axes, or a grid of them, optional
        ``1 × len(metrics)`` axes (``2 × len(metrics)`` with `against`), row by
        row; the title then goes into the first.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ConfigError
        When a column is not in the table, or `ax` does not hold one axes per panel.
    """
    metrics = [metrics] if isinstance(metrics, str) else list(metrics)  # one name is one column
    for c in [*metrics, *([against] if against else [])]:
        if c not in result.table:
            raise ConfigError(
                f"{quote(c)}: not a column of the batch's table{did_you_mean(c, list(result.table))} "
                "(e.g. IAE.x, or a varied path)"
            )
    ok = result.ok
    rows = 2 if against else 1
    with style():
        canvas = _figure(
            rows,
            len(metrics),
            figsize=figsize or (3.6 * len(metrics), 3.0 * rows),
            sharex=False,
            fig=fig,
            ax=ax,
            what="montecarlo()" + (" with against" if against else ""),
        )
        axes = canvas.axes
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
        canvas.title(
            # no failure rate of an empty batch (it would read "nan% failed")
            title
            or f"{result.scenario.name}: {len(result)} runs, seed {result.seed}"
            + (f", {result.failure_rate:.1%} failed" if len(result) else "")
        )
    return canvas.fig


#: The views :func:`animate` draws.
ANIMATION_VIEWS = ("3d", "top-side")
#: The most points of a path (trail, reference) one frame draws: more do not
#: show at an animation's size and only slow each frame down.
_MAX_POINTS = 1500
#: The longest an animation lasts by default, in seconds (a longer run plays faster).
_MAX_DURATION = 10.0


def _positive(field: str, value: Any) -> float:
    """`value` as a finite number > 0, else a :class:`ConfigError` naming `field`."""
    import math

    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"{field} = {quote(value)}: must be a number > 0")
    x = float(value)
    if not (math.isfinite(x) and x > 0):
        raise ConfigError(f"{field} = {quote(value)}: must be a finite number > 0")
    return x


def _ffmpeg() -> str | None:
    """The ffmpeg executable matplotlib would use (``rcParams["animation.ffmpeg_path"]``), if installed."""
    import shutil

    import matplotlib as mpl

    return shutil.which(mpl.rcParams["animation.ffmpeg_path"])


class _GifSink:
    """Frames into a GIF with Pillow (it comes with matplotlib), on one palette:
    the first frame's adaptive palette (it holds the background, the legend's
    colours and every moving line), to which each frame is mapped as it comes —
    a few milliseconds, where an adaptive palette per frame takes a hundred —
    so the frames held are one byte a pixel."""

    def __init__(self, target: Path, fps: float):
        self.target, self.fps = target, fps
        self.frames: list[Any] = []

    def add(self, rgba: np.ndarray) -> None:
        from PIL import Image

        rgb = Image.fromarray(np.ascontiguousarray(rgba[..., :3]))
        if self.frames:
            self.frames.append(rgb.quantize(palette=self.frames[0], dither=Image.Dither.NONE))
        else:
            self.frames.append(rgb.convert("P", palette=Image.Palette.ADAPTIVE))

    def close(self) -> None:
        first, *rest = self.frames
        # GIF times are in hundredths of a second
        first.save(self.target, save_all=True, append_images=rest, duration=round(1000 / self.fps), loop=0)

    def abort(self) -> None:
        self.frames.clear()


class _Mp4Sink:
    """Frames piped to ffmpeg as raw RGBA, encoded H.264 (yuv420p, which every
    player reads; the frame padded to even sides as that needs)."""

    def __init__(self, target: Path, fps: float, ffmpeg: str):
        self.target, self.fps, self.ffmpeg = target, fps, ffmpeg
        self.proc: Any = None  # a subprocess.Popen once the first frame gives the size

    def add(self, rgba: np.ndarray) -> None:
        import subprocess

        if self.proc is None:
            h, w = rgba.shape[:2]
            args = [self.ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba"]
            args += ["-s", f"{w}x{h}", "-r", f"{self.fps:g}", "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]
            args += ["-c:v", "libx264", "-pix_fmt", "yuv420p", str(self.target)]
            self.proc = subprocess.Popen(args, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        assert self.proc.stdin is not None
        self.proc.stdin.write(np.ascontiguousarray(rgba).tobytes())

    def close(self) -> None:
        assert self.proc is not None
        _, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise RuntimeError(f"ffmpeg failed writing {self.target}: {err.decode(errors='replace').strip()}")

    def abort(self) -> None:
        if self.proc is not None:  # stop the encoder: the drawing failed
            self.proc.kill()
            self.proc.communicate()


def _sink(target: Path, fps: float) -> Any:
    """Where the frames go, by `target`'s suffix, checked before anything is drawn."""
    suffix = target.suffix.lower()
    if suffix == ".gif":
        return _GifSink(target, fps)
    if suffix == ".mp4":
        ffmpeg = _ffmpeg()
        if ffmpeg is None:
            raise ConfigError(
                f"path = {quote(str(target))}: writing MP4 needs ffmpeg, which is not installed "
                "(not on PATH, nor at rcParams['animation.ffmpeg_path']): install it, or write a .gif"
            )
        return _Mp4Sink(target, fps, ffmpeg)
    raise ConfigError(f"path = {quote(str(target))}: use a file name ending in .gif or .mp4")


def _rotation(attitude: np.ndarray) -> np.ndarray:
    """Body-to-world rotations ``R = Rz(ψ) Ry(θ) Rx(φ)`` (docs/rigid-body.md (1))
    of ZYX Euler angles ``(n, 3)``, as ``(n, 3, 3)``."""
    phi, theta, psi = attitude[:, 0], attitude[:, 1], attitude[:, 2]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.stack(
        [
            np.stack([ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp], axis=-1),
            np.stack([ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp], axis=-1),
            np.stack([-st, sf * ct, cf * ct], axis=-1),
        ],
        axis=-2,
    )


#: The rotors in the body frame, in arm lengths: rotor 1 on +x, 2 on +y, 3 on −x,
#: 4 on −y (docs/rigid-body.md, from the map (6)).
_ROTORS = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def frame_times(result: Any, fps: float, duration: float | None = None) -> np.ndarray:
    """The sample index of each frame :func:`animate` draws: frames evenly spaced
    in time over the run, ``fps × duration`` of them (rounded, at least one).

    Parameters
    ----------
    result : SimResult
        The run.
    fps : float
        Frames per second of the animation.
    duration : float, optional
        Seconds the animation lasts (default: the run's simulated time, so it
        plays in real time, at most 10 s).

    Returns
    -------
    ndarray of int
        Per frame, the last recorded sample at or before its time.

    Raises
    ------
    ConfigError
        When `fps` or `duration` is not a number > 0, or the run has no samples.
    """
    _one_run(result, "frame_times()")
    fps = _positive("fps", fps)
    t = np.asarray(result.t, dtype=np.float64)
    if len(t) == 0:
        raise ConfigError(f"result {quote(result.name)}: no samples to animate")
    span = float(t[-1] - t[0])
    duration = min(span, _MAX_DURATION) if duration is None else _positive("duration", duration)
    frames = max(1, int(fps * duration + 0.5))
    times = np.linspace(t[0], t[-1], frames)
    return np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)


def animate(
    result: Any,
    path: str | os.PathLike[str],
    *,
    fps: float = 10,
    duration: float | None = None,
    view: str = "3d",
    trail: float | None = None,
    arm_length: float | None = None,
    dpi: int = 80,
    figsize: tuple[float, float] | None = None,
    title: str | None = None,
) -> Path:
    """Writes an animation of the vehicle flying its path: a GIF, or an MP4 where
    ffmpeg is installed.

    Each frame draws the body frame from the recorded attitude at the recorded
    position — the arm of rotors 1 and 3 (body x; rotor 1, the nose, marked), the
    arm of rotors 2 and 4 (body y), the thrust axis — with the trail flown so far,
    the reference path (dashed) and the time. The figure is drawn once and only
    the moving lines each frame (tens of milliseconds a frame).

    Parameters
    ----------
    result : SimResult
        The run (any recording: ``ftsc.simulate``, a loop of your own).
    path : str or path
        The file to write: ``.gif`` (with Pillow, which comes with matplotlib) or
        ``.mp4`` (H.264 with ffmpeg). Its folder is made if missing.
    fps : float
        Frames per second.
    duration : float, optional
        Seconds the animation lasts (default: the run's simulated time, real
        time, but at most 10 s). The frames, ``fps × duration`` (rounded, at least one),
        are spread evenly over the run (:func:`frame_times`), so a long run is
        subsampled, not cut.
    view : {"3d", "top-side"}
        One 3-D view, or a top view (x–y) beside a side view (x–z).
    trail : float, optional
        Seconds of path shown behind the vehicle (default: all of it).
    arm_length : float, optional
        Drawn arm length in metres (default: the vehicle's ``L``, enlarged to 7 %
        of the path's extent when that is too small to see).
    dpi : int
        Resolution of the frames (pixels per inch of `figsize`).
    figsize : (float, float), optional
        Size of the frames, inches (default 5 × 4.5 for ``"3d"``, 8 × 4 for ``"top-side"``).
    title : str, optional
        Above the views (default: the run's name).

    Returns
    -------
    pathlib.Path
        The file written. The figure is matplotlib's but not pyplot's: nothing
        is left open (in a notebook, show the file with ``IPython.display.Image``).

    Raises
    ------
    ConfigError
        Before anything is drawn: a suffix other than ``.gif``/``.mp4``, MP4
        without ffmpeg, `fps`, `duration`, `trail`, `arm_length` or `dpi` not a
        number > 0, an unknown `view`, a run without samples.
    """
    _one_run(result, "animate()")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    target = Path(path)
    fps = _positive("fps", fps)
    sink = _sink(target, fps)
    if view not in ANIMATION_VIEWS:
        raise ConfigError(f"view = {quote(view)}: use one of {', '.join(map(repr, ANIMATION_VIEWS))}")
    trail = None if trail is None else _positive("trail", trail)
    dpi = max(1, round(_positive("dpi", dpi)))
    arm = None if arm_length is None else _positive("arm_length", arm_length)
    frames = frame_times(result, fps, duration)
    t = np.asarray(result.t, dtype=np.float64)
    pos = np.asarray(result.position, dtype=np.float64)
    ref = np.asarray(result.position_ref, dtype=np.float64)
    R = _rotation(np.asarray(result.attitude, dtype=np.float64)[frames])
    every = np.concatenate([pos, ref])
    every = every[np.all(np.isfinite(every), axis=1)]
    lo, hi = (every.min(axis=0), every.max(axis=0)) if len(every) else (np.zeros(3), np.ones(3))
    extent = float(max(np.max(hi - lo), 1e-3))
    if arm is None:
        arm = max(float(result.scenario["vehicle.L"]), 0.07 * extent)
    pad = 1.3 * arm + 0.05 * extent
    lo, hi = lo - pad, hi + pad
    stride = max(1, -(-len(t) // _MAX_POINTS))
    ref_shown = np.concatenate([ref[::stride], ref[-1:]])

    with style():
        fig = Figure(figsize=figsize or ((5.0, 4.5) if view == "3d" else (8.0, 4.0)), dpi=dpi, layout="constrained")
        canvas = FigureCanvasAgg(fig)
        if view == "3d":
            ax3 = fig.add_subplot(projection="3d")
            panels: list[tuple[Any, tuple[int, ...]]] = [(ax3, (0, 1, 2))]
            # equal scales (a flat path keeps a quarter of the largest), zoomed out
            # so the z label stays in the frame
            ax3.set_box_aspect(np.maximum(hi - lo, 0.25 * np.max(hi - lo)), zoom=0.88)
        else:
            top, side = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
            panels = [(top, (0, 1)), (side, (0, 2))]
            top.set_title("top view")
            side.set_title("side view")
        names = TEX_LABELS["position"]
        artists = []
        for ax, dims in panels:
            ax.plot(*(ref_shown[:, d] for d in dims), label="reference", **REFERENCE)
            ax.plot(*([ref[-1, d]] for d in dims), color="0.15", marker="*", markersize=8, linestyle="none")
            empty: list[list[float]] = [[] for _ in dims]
            lines = (
                ax.plot(*empty, color=COLORS[0], linewidth=1.2, label="flown")[0],  # the trail
                ax.plot(*empty, color="0.1", linewidth=2.2, solid_capstyle="round")[0],  # rotors 1–3
                ax.plot(*empty, color="0.45", linewidth=2.2, solid_capstyle="round")[0],  # rotors 2–4
                ax.plot(*empty, color=COLORS[1], marker="o", markersize=5, linestyle="none")[0],  # rotor 1
                ax.plot(*empty, color=COLORS[2], linewidth=1.2)[0],  # thrust axis
            )
            for k, d in enumerate(dims):
                getattr(ax, f"set_{'xyz'[k]}lim")(lo[d], hi[d])
                getattr(ax, f"set_{'xyz'[k]}label")(names[d])
            if len(dims) == 2:
                ax.set_aspect("equal", adjustable="box")
            else:
                from matplotlib.ticker import MaxNLocator

                for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
                    axis.set_major_locator(MaxNLocator(4))
            for line in lines:
                line.set_animated(True)  # left out of the background, drawn per frame
            artists.append((ax, dims, lines))
        clock = fig.text(0.02, 0.98, "", ha="left", va="top", fontsize=9, family="monospace", animated=True)
        panels[0][0].legend(loc="upper right", fontsize=7)
        fig.suptitle(title if title is not None else result.name)
        # the background once (with the layout), then only the moving lines per frame
        canvas.draw()
        fig.set_layout_engine("none")
        background = canvas.copy_from_bbox(fig.bbox)

        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            for i, k in enumerate(int(k) for k in frames):
                p = pos[k]
                rotors = p + arm * (R[i] @ _ROTORS.T).T
                first = 0 if trail is None else int(np.searchsorted(t, t[k] - trail, side="left"))
                # at most _MAX_POINTS samples of trail, ending where the vehicle is
                flown = np.concatenate([pos[first:k:stride], pos[k : k + 1]])
                shapes = (flown, rotors[[0, 2]], rotors[[1, 3]], rotors[[0]], np.stack([p, p + 0.6 * arm * R[i][:, 2]]))
                canvas.restore_region(background)
                for ax, dims, lines in artists:
                    for line, xyz in zip(lines, shapes):
                        if len(dims) == 3:
                            line.set_data_3d(xyz[:, 0], xyz[:, 1], xyz[:, 2])
                        else:
                            line.set_data(xyz[:, dims[0]], xyz[:, dims[1]])
                        ax.draw_artist(line)
                clock.set_text(f"t = {t[k]:.2f} s")
                fig.draw_artist(clock)
                sink.add(np.asarray(canvas.buffer_rgba()))
        except BaseException:
            sink.abort()
            raise
        sink.close()
    return target


def save(
    fig: Any, path: str | os.PathLike[str], formats: Sequence[str] | str | None = None, dpi: int = 150
) -> list[Path]:
    """Writes a figure as PNG, PDF and/or SVG, without timestamps (the same
    figure gives the same bytes).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or path
        The file. A suffix ``.png``, ``.pdf`` or ``.svg`` (any case) is the
        format's; with `formats`, it is replaced by each format's. Any other
        suffix is part of the name: ``"run_dt=0.001"`` gives
        ``run_dt=0.001.png``.
    formats : sequence of str or str, optional
        ``("png", "pdf", "svg")`` or ``"png,pdf"`` (default: `path`'s format,
        else png).
    dpi : int
        Resolution of PNG files (PDF and SVG are vector).

    Returns
    -------
    list of pathlib.Path
        The files written (their folders made if missing). Each is written
        whole or not at all: to a temporary file beside it, then renamed over
        the old one (whose permissions it keeps), so an interrupted save leaves
        no truncated figure. A link is followed; a file with other hard links,
        a device or a pipe is written in place.

    Raises
    ------
    ValueError
        For a format other than png, pdf, svg, or a `dpi` that is not a
        positive number or makes a PNG larger than 16384 pixels a side.
    """
    p = Path(path)
    own = p.suffix.lower().lstrip(".")
    if own not in FIGURE_FORMATS:
        own = ""
    formats = figure_formats([own or "png"] if formats is None else formats)
    if "png" in formats:
        if isinstance(dpi, bool) or not isinstance(dpi, numbers.Real) or not math.isfinite(dpi) or dpi <= 0:
            raise ValueError(f"dpi = {dpi!r}: must be a positive number")
        w, h = (float(x) * dpi for x in fig.get_size_inches())
        if max(w, h) > MAX_PIXELS:
            raise ValueError(
                f"dpi = {dpi!r}: makes a {w:.0f} × {h:.0f} pixel PNG of this figure; at most {MAX_PIXELS} pixels a side"
            )
    stem = p.with_suffix("") if own else p
    out = []
    with style():
        for fmt in formats:
            # the user's own spelling of the suffix where it is this format's
            target = p if fmt == own else stem.with_name(f"{stem.name}.{fmt}")
            target.parent.mkdir(parents=True, exist_ok=True)
            # through a link to the file it names; a device or a pipe is written as it is
            real = Path(os.path.realpath(target))
            old = real.stat() if real.exists() else None
            if old is not None and (not real.is_file() or old.st_nlink > 1):
                # a device, a pipe, or a file with other names: written as it is,
                # as a rename would leave the other names on the old figure
                fig.savefig(real, dpi=dpi, format=fmt, metadata=_metadata(fmt))
            else:
                part = real.with_name(f".{real.name}.{os.getpid()}.part")
                try:
                    fig.savefig(part, dpi=dpi, format=fmt, metadata=_metadata(fmt))
                    if old is not None:  # the file keeps its permissions
                        os.chmod(part, stat.S_IMODE(old.st_mode))
                    os.replace(part, real)
                finally:
                    part.unlink(missing_ok=True)
            out.append(target)
    return out


#: The formats :func:`save` writes.
FIGURE_FORMATS = ("png", "pdf", "svg")


def figure_formats(formats: Sequence[str] | str) -> list[str]:
    """`formats` (``("png", "pdf")`` or ``"png,pdf"``, any case, dots or not) as
    :func:`save` takes them: lower-case names of :data:`FIGURE_FORMATS`.

    Raises
    ------
    ValueError
        For a format other than png, pdf, svg.
    """
    if isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    out = [str(f).lower().lstrip(".") for f in formats]
    bad = [f for f in out if f not in FIGURE_FORMATS]
    if bad:
        raise ValueError(f"unsupported figure format {bad[0]!r} (png, pdf, svg)")
    return out


#: The most pixels a side of a PNG :func:`save` writes (matplotlib's limit is
#: 2^16; a figure of 9 inches at 10,000 dpi would need some 20 GB).
MAX_PIXELS = 16384


def _metadata(fmt: str) -> dict[str, Any]:
    # reproducible files: no creation date, so re-running gives the same bytes
    if fmt == "png":
        return {"Software": None}
    if fmt == "pdf":
        return {"CreationDate": None, "Producer": None}
    if fmt == "svg":
        return {"Date": None}
    return {}
