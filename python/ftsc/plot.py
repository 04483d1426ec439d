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
:func:`disturbance`        Fig. 12                d and its estimate D̂
:func:`convergence`        (theory, SPEC §13)     |s|, |e| with the bounds
:func:`overview`           —                      one run, four panels
=========================  =====================  =========================

:func:`save` writes a figure as PNG (150 dpi by default) and/or vector PDF/SVG.
matplotlib is imported on first use, so ``import ftsc`` stays light.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .metrics import run_labels

__all__ = [
    "position",
    "attitude",
    "position_control",
    "attitude_control",
    "trajectory",
    "disturbance",
    "convergence",
    "overview",
    "save",
    "style",
    "COLORS",
    "STYLE",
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

_TEX = {
    "position": (r"$x$ [m]", r"$y$ [m]", r"$z$ [m]"),
    "attitude": (r"$\phi$ [rad]", r"$\theta$ [rad]", r"$\psi$ [rad]"),
    "virtual_control": (r"$U_x$ [m/s$^2$]", r"$U_y$ [m/s$^2$]", r"$U_z$ [m/s$^2$]"),
    "torque": (r"$\tau_x$ [N$\cdot$m]", r"$\tau_y$ [N$\cdot$m]", r"$\tau_z$ [N$\cdot$m]"),
    "disturbance": (
        r"$d_x$ [m/s$^2$]",
        r"$d_y$ [m/s$^2$]",
        r"$d_z$ [m/s$^2$]",
        r"$d_\phi$ [rad/s$^2$]",
        r"$d_\theta$ [rad/s$^2$]",
        r"$d_\psi$ [rad/s$^2$]",
    ),
    "sym_position": (r"$x$", r"$y$", r"$z$"),
    "sym_attitude": (r"$\phi$", r"$\theta$", r"$\psi$"),
    "sym_control": (r"$U_x$", r"$U_y$", r"$U_z$"),
    "sym_torque": (r"$\tau_x$", r"$\tau_y$", r"$\tau_z$"),
    "sym_dist": (r"x", r"y", r"z", r"\phi", r"\theta", r"\psi"),
}
TIME_LABEL = r"$t$ [s]"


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


def position(results: Any, labels: Sequence[str] | None = None, *, title: str | None = "Position tracking", t_range=None, figsize=None):
    """Position tracking, x, y, z against the reference (paper Figs. 3 and 8)."""
    return _stack(_runs(results, labels), "position", _TEX["position"], ref="position_ref", title=title, t_range=t_range, figsize=figsize)


def attitude(results: Any, labels: Sequence[str] | None = None, *, title: str | None = "Attitude convergence", t_range=None, figsize=None):
    """Attitude φ, θ, ψ against the filtered attitude reference (paper Figs. 4 and 9).
    φ_d and θ_d come from each run's own position loop, so they are drawn per run."""
    return _stack(_runs(results, labels), "attitude", _TEX["attitude"], ref="attitude_ref", title=title, t_range=t_range, figsize=figsize)


def position_control(results: Any, labels: Sequence[str] | None = None, *, title: str | None = "Position controller outputs", t_range=None, figsize=None):
    """The position controller's outputs Ux, Uy, Uz (paper Figs. 5 and 10)."""
    return _stack(_runs(results, labels), "virtual_control", _TEX["virtual_control"], ref=None, title=title, t_range=t_range, figsize=figsize)


def attitude_control(results: Any, labels: Sequence[str] | None = None, *, title: str | None = "Attitude controller outputs", t_range=None, figsize=None):
    """The attitude controller's outputs τx, τy, τz (paper Figs. 6 and 11)."""
    return _stack(_runs(results, labels), "torque", _TEX["torque"], ref=None, title=title, t_range=t_range, figsize=figsize)


def trajectory(results: Any, labels: Sequence[str] | None = None, *, title: str | None = "3-D trajectory", figsize=None):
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
        targets = {tuple(np.round(r.position_ref[-1], 12)) for _, r in runs}
        for k, tgt in enumerate(targets):
            ax.scatter(*tgt, color="0.15", marker="*", s=70, depthshade=False, label="set-point" if k == 0 else None)
        ax.set_xlabel(_TEX["position"][0])
        ax.set_ylabel(_TEX["position"][1])
        ax.set_zlabel(_TEX["position"][2])
        ax.legend(loc="upper left")
        if title:
            ax.set_title(title)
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
    names = ("x", "y", "z", "phi", "theta", "psi")
    if channels == "auto":
        chans = [0, 1, 2] + [
            k
            for k in (3, 4, 5)
            if any(np.max(np.abs(r.disturbance[:, k])) > _NEGLIGIBLE or np.max(np.abs(r.disturbance_estimate[:, k])) > _NEGLIGIBLE for _, r in runs)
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
                    ax.plot(r.t, ds[i], color=COLORS[i % len(COLORS)], linestyle=REFERENCE["linestyle"], linewidth=0.9, label=f"$d$ ({lab})")
            for i, (lab, r) in enumerate(runs):
                if _has_observer(r, group):
                    ax.plot(r.t, r.disturbance_estimate[:, k], color=COLORS[i % len(COLORS)], label=rf"$\hat D$ ({lab})", zorder=_zorder(i, n))
            ax.set_ylabel(_TEX["disturbance"][k])
            _time_window(ax, runs, t_range)
        axes[-1, 0].set_xlabel(TIME_LABEL)
        _legend(fig, axes[0, 0])
        if title:
            fig.suptitle(title)
    return fig


def convergence(result: Any, bounds: Any = None, *, title: str | None = None, figsize=None):
    """|s| and |e| of one FTSC run on a log scale, per group (position left,
    attitude right), with the theory bounds of SPEC §13 as dashed vertical lines —
    T_r1 on the |s| panels, T_r = T_r1 + T_r2 on the |e| panels, a bound past the
    end of the run written at the right edge — and the simulated entry into the
    band (:func:`ftsc.theory.settling_time_bound`) as dots. `bounds` is that
    function's table (computed from the run if omitted)."""
    from matplotlib.lines import Line2D

    from . import theory

    rows = theory.bound_rows(result) if bounds is None else theory.as_rows(bounds)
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
                    sym = _TEX["sym_dist"][k]
                    ax.semilogy(result.t, np.where(y > 0, y, np.nan), color=c, label=f"${tag}_{{{sym}}}$", linewidth=1.0)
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
                    ax.text(0.98, 0.04, "beyond the run:\n" + "\n".join(notes), transform=ax.transAxes, ha="right", va="bottom", fontsize=7)
                ax.set_xlim(result.t[0], t_end)
                ax.legend(loc="upper right", ncols=3)
        for col, grp in enumerate(("position", "attitude")):
            axes[0, col].set_title(f"{grp} group")
            axes[1, col].set_xlabel(TIME_LABEL)
        axes[0, 0].set_ylabel(r"$|s|$")
        axes[1, 0].set_ylabel(r"$|e|$ [m] or [rad]")
        key = [
            Line2D([], [], color="0.2", linestyle=(0, (4, 2)), linewidth=0.9, label=r"theory bound ($T_{r1}$ for $|s|$, $T_r$ for $|e|$)"),
            Line2D([], [], color="0.2", marker="o", markersize=4, linestyle="none", label="simulated: enters the band and stays"),
        ]
        fig.legend(handles=key, loc="outside lower center", ncols=2)
        fig.suptitle(title or f"Convergence vs. theory bounds ({result.name})")
    return fig


def overview(result: Any, *, title: str | None = None, t_range=None, figsize=None):
    """One run in four panels: position vs reference, attitude vs reference,
    virtual control (Ux, Uy, Uz) and torques (τx, τy, τz). ``SimResult.plot()``."""
    r = result
    with style():
        fig, axes = _figure(2, 2, figsize=figsize or (9.0, 5.6))
        panels = (
            (axes[0, 0], r.position, r.position_ref, _TEX["sym_position"], "position [m]"),
            (axes[0, 1], r.attitude, r.attitude_ref, _TEX["sym_attitude"], "attitude [rad]"),
            (axes[1, 0], r.virtual_control, None, _TEX["sym_control"], r"virtual control [m/s$^2$]"),
            (axes[1, 1], r.torque, None, _TEX["sym_torque"], r"torque [N$\cdot$m]"),
        )
        for ax, y, ref, syms, ylabel in panels:
            for k in range(3):
                c = CHANNEL_COLORS[k]
                ax.plot(r.t, y[:, k], color=c, label=syms[k], linewidth=1.1)
                if ref is not None:
                    ax.plot(r.t, ref[:, k], color=c, linestyle=(0, (4, 2)), linewidth=0.9, alpha=0.8)
            ax.set_ylabel(ylabel)
            if t_range is not None:
                ax.set_xlim(*t_range)
            else:
                ax.set_xlim(r.t[0], r.t[-1])
            ax.legend(loc="best", ncols=3)
        axes[0, 0].plot([], [], color="0.3", linestyle=(0, (4, 2)), linewidth=0.9, label="reference (dashed)")
        axes[0, 0].legend(loc="best", ncols=2)
        for ax in axes[1]:
            ax.set_xlabel(TIME_LABEL)
        status = "" if r.success else f" — {r.message}"
        fig.suptitle(title or f"{r.name}{status}")
    return fig


def montecarlo(result: Any, metrics: Sequence[str] = ("IAE.x", "IAE.y", "IAE.z"), against: str | None = None, *,
               bins: int = 40, title: str | None = None, figsize=None):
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
            ax.set_xlabel(m)
            ax.set_ylabel("runs")
            if against:
                ax = axes[1, j]
                ax.scatter(result[against][ok], result[m][ok], s=6, color=CHANNEL_COLORS[j % len(CHANNEL_COLORS)], label="ok")
                bad = ~ok
                if np.any(bad):
                    lo = np.nanmin(result[m][ok]) if np.any(ok) else 0.0
                    ax.scatter(result[against][bad], np.full(int(bad.sum()), lo), marker="x", s=14, color="0.2",
                               label=f"failed ({int(bad.sum())})")
                ax.set_xlabel(against)
                ax.set_ylabel(m)
                ax.legend(loc="best")
        fig.suptitle(title or f"{result.scenario.name}: {len(result)} runs, seed {result.seed}, "
                     f"{result.failure_rate:.1%} failed")
    return fig


def save(fig: Any, path: str | os.PathLike[str], formats: Sequence[str] | str | None = None, dpi: int = 150) -> list[Path]:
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
