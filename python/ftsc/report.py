"""``ftsc reproduce``: the paper's runs, every figure, ``metrics.csv``,
``theory.csv`` and a ``report.md`` that checks the paper's three claims with
numbers.

The paper (Chen, Wang & Hu) shows only figures (Figs. 3–12) and makes three claims:

1. FTSC tracks faster than TSMC (Case I);
2. FTSC has no chattering, TSMC does (Case I);
3. the disturbance observer gives better disturbance rejection (Case II).

Each claim gets a decision rule fixed here in advance (:data:`RULES`), the numbers
it is decided on, and the numbers that qualify it. No pandas needed.
"""

from __future__ import annotations

import csv
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, schema
from . import metrics as _metrics
from . import theory as _theory
from .labels import CHANNEL_SYMBOLS, CONTROL_SYMBOLS, channel_unit, run_labels
from .plot import figure_formats
from .scenario import Scenario, scenarios
from .simulation import simulate

__all__ = ["CHATTER_RATIO", "RULES", "T_DISTURBANCE", "T_STEADY", "Claim", "Reproduction", "paper_runs", "reproduce"]

#: Case II: the disturbance switches on at this time (s).
T_DISTURBANCE = 3.0
#: Case I: chattering is measured after this time (s), when both controllers have
#: settled (their settling times are below 4 s), so the total variation of the
#: control is what it keeps doing at rest, not the 2 m transient.
T_STEADY = 5.0
#: "By a wide margin": TSMC's steady-state total variation over FTSC's, per channel.
CHATTER_RATIO = 10.0
#: A second step size for the chattering check: a smooth control's total variation
#: converges as dt → 0, a switching control's grows like 1/dt.
DT_FINE = 5e-4

#: The settling band, as the report writes it ("2 %").
BAND = f"{100 * schema.SETTLING_BAND:g} %"

RULES = {
    1: f"supported if FTSC's {BAND} settling time is shorter than TSMC's on each of x, y, z",
    2: f"supported if, on every control channel, TSMC's total variation over t ≥ {T_STEADY:g} s "
    f"(at rest) is at least {CHATTER_RATIO:g}× FTSC's",
    3: f"supported if the IAE over t ≥ {T_DISTURBANCE:g} s is lower with the DO on each disturbed axis (x, y, z)",
}
CLAIMS = {
    1: "FTSC tracks faster than TSMC (Case I)",
    2: "FTSC has no chattering, TSMC does (Case I)",
    3: "The disturbance observer gives better disturbance rejection (Case II)",
}
# channels in the order of docs/semantics.md §1: x, y, z, φ, θ, ψ; the controls
# Ux, Uy, Uz, τx, τy, τz
CHANNELS, CONTROLS = schema.CHANNELS, schema.CONTROLS
POSITION = CHANNELS[:3]
#: The yaw ψ: with x, y, z the channels that have a set-point step.
YAW = CHANNELS[5]
_SYM = {**CHANNEL_SYMBOLS, **CONTROL_SYMBOLS}


def fine_name(run: str) -> str:
    """Name of `run` re-run at the finer step :data:`DT_FINE` (the chattering check).

    Parameters
    ----------
    run : str
        A run's name.

    Returns
    -------
    str

    Examples
    --------
    >>> fine_name("case1")
    'case1@dt=0.0005'
    """
    return f"{run}@dt={DT_FINE:g}"


def paper_runs() -> dict[str, list[str]]:
    """The built-in runs of each case.

    Returns
    -------
    dict of str to list of str
        ``"case1"``: FTSC and TSMC, plus the PID baseline ``case1-pid`` when this
        build has it; ``"case2"``: FTSC without and with the DO.

    Examples
    --------
    >>> paper_runs()["case2"]
    ['case2', 'case2-do']
    """
    have = scenarios()
    case1 = ["case1", "case1-tsmc"] + (["case1-pid"] if "case1-pid" in have else [])
    return {"case1": case1, "case2": ["case2", "case2-do"]}


# --- results ---------------------------------------------------------------------------
@dataclass
class Claim:
    """One of the paper's claims, decided by its rule (:data:`RULES`).

    Attributes
    ----------
    number : int
        1, 2 or 3, as the paper's order (:data:`CLAIMS`).
    statement : str
        The claim.
    rule : str
        The decision rule, fixed before the runs.
    supported : bool
        What the rule decided.
    summary : str
        The numbers it was decided on, in one line.
    rows : list of (str, str, float)
        ``(metric, channel, t_from)`` of the claim's table in ``report.md``.
    runs : list of str
        The runs of that table, in column order.
    notes : list of str
        What qualifies the verdict.
    """

    number: int
    statement: str
    rule: str
    supported: bool
    summary: str
    #: rows of (metric, channel, t_from) shown in the claim's table
    rows: list[tuple[str, str, float]] = field(default_factory=list)
    #: the runs of the table, in column order
    runs: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        """``"supported"`` or ``"not supported"``."""
        return "supported" if self.supported else "not supported"


@dataclass
class Reproduction:
    """What :func:`reproduce` did.

    Attributes
    ----------
    out : pathlib.Path
        The folder written to.
    files : list of pathlib.Path
        Every file written (``metrics.csv``, ``theory.csv``, the figures, ``report.md``).
    claims : list of Claim
        The three claims and their verdicts.
    seconds : float
        Wall time (s).
    runs : dict of str to SimResult
        Every run, by name (the fine-step re-runs as :func:`fine_name`).
    """

    out: Path
    files: list[Path]
    claims: list[Claim]
    seconds: float
    runs: dict[str, Any]


def _fmt(v: float) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v:.4g}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


class _Book:
    """Every number of the report: ``(run, metric, channel, t_from) → value``."""

    def __init__(self) -> None:
        self.values: dict[tuple[str, str, str, float], float] = {}
        self.results: dict[str, Any] = {}

    def add(self, key: str, result: Any, windows: Sequence[float]) -> None:
        self.results[key] = result
        for t_from in (0.0, *windows):
            m = _metrics.compute(result) if t_from == 0.0 else _metrics.compute(result, t_from=t_from)
            for name in schema.METRICS:
                for k, ch in enumerate(schema.metric_channels(name)):
                    self.values[(key, name, ch, float(t_from))] = float(m[name][k])

    def __call__(self, run: str, metric: str, channel: str, t_from: float = 0.0) -> float:
        return self.values[(run, metric, channel, float(t_from))]

    def write_csv(self, path: Path) -> None:
        with path.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["run", "metric", "channel", "t_from", "value"])
            for (run, metric, ch, t_from), v in self.values.items():
                w.writerow([run, metric, ch, f"{t_from:g}", repr(v)])


def _metric_cell(metric: str, t_from: float) -> str:
    window = f" (t ≥ {t_from:g} s)" if t_from else ""
    return f"`{metric}`{window}"


def _claim_table(book: _Book, claim: Claim, labels: dict[str, str], ratio: tuple[str, str] | None = None) -> str:
    header = ["metric", "channel"] + [f"{labels[r]} (`{r}`)" for r in claim.runs]
    if ratio:
        header.append(f"ratio {labels[ratio[0]]} / {labels[ratio[1]]}")
    rows = []
    for metric, ch, t_from in claim.rows:
        vals = [book(r, metric, ch, t_from) for r in claim.runs]
        cells = [_metric_cell(metric, t_from), _SYM[ch]] + [_fmt(v) for v in vals]
        if ratio:
            a, b = book(ratio[0], metric, ch, t_from), book(ratio[1], metric, ch, t_from)
            cells.append(_fmt(a / b) if b != 0 else ("∞" if a > 0 else "—"))
        rows.append(cells)
    return _table(header, rows)


# --- the three claims ---------------------------------------------------------------------
def _claim1(book: _Book, case1: list[str], labels: dict[str, str]) -> Claim:
    f, t = "case1", "case1-tsmc"
    st = {r: [book(r, "settling_time", ch) for ch in POSITION] for r in (f, t)}
    ok = all(math.isfinite(a) and (math.isnan(b) or a < b) for a, b in zip(st[f], st[t]))
    summary = f"{BAND} settling time x/y/z: " + "FTSC {} s vs TSMC {} s".format(
        "/".join(_fmt(v) for v in st[f]), "/".join(_fmt(v) for v in st[t])
    )
    rows = (
        [("settling_time", ch, 0.0) for ch in (*POSITION, YAW)]
        + [("IAE", ch, 0.0) for ch in (*POSITION, YAW)]
        + [("ITAE", ch, 0.0) for ch in POSITION]
        + [("overshoot", ch, 0.0) for ch in (*POSITION, YAW)]
    )
    c = Claim(1, CLAIMS[1], RULES[1], ok, summary, rows, list(case1))
    iae_ratio = [book(t, "IAE", ch) / book(f, "IAE", ch) for ch in POSITION]
    c.notes.append(f"FTSC's IAE on x, y, z is {min(iae_ratio):.2g}–{max(iae_ratio):.2g}× smaller than TSMC's.")
    step = _metrics.step_sizes(book.results[f])
    for ch in (*POSITION, YAW):
        k = CHANNELS.index(ch)
        of, ot = book(f, "overshoot", ch), book(t, "overshoot", ch)
        if of > 0.01 * abs(step[k]) and of > ot:
            unit = channel_unit(ch)
            c.notes.append(
                f"Against FTSC: it overshoots {_SYM[ch]} by {of:.3g} {unit} ({100 * of / abs(step[k]):.1f} % of the step), TSMC by {ot:.2g} {unit}."
            )
    sf, stt = book(f, "settling_time", YAW), book(t, "settling_time", YAW)
    if math.isfinite(sf) and math.isfinite(stt) and sf > stt:
        c.notes.append(
            f"Against FTSC: TSMC settles the yaw ψ slightly sooner ({_fmt(stt)} s vs {_fmt(sf)} s); the claim is about position tracking."
        )
    if "case1-pid" in case1:
        sp = [book("case1-pid", "settling_time", ch) for ch in POSITION]
        c.notes.append(
            "Context (not part of the claim): the PID baseline settles x/y/z in {} s.".format(
                "/".join(_fmt(v) for v in sp)
            )
        )
    return c


def _claim2(book: _Book, labels: dict[str, str]) -> Claim:
    f, t = "case1", "case1-tsmc"
    ss = {r: [book(r, "chattering", u, T_STEADY) for u in CONTROLS] for r in (f, t)}
    ratios = [b / a if a > 0 else math.inf for a, b in zip(ss[f], ss[t])]
    ok = all(r >= CHATTER_RATIO for r in ratios)
    full = [book(t, "chattering", u) / book(f, "chattering", u) for u in CONTROLS]
    summary = (
        f"total variation at rest (t ≥ {T_STEADY:g} s): TSMC/FTSC ≥ {_fmt(min(ratios))}× on every control channel; "
        f"chattering index over the whole run (docs/semantics.md §12): TSMC/FTSC {_fmt(min(full))}–{_fmt(max(full))}×"
    )
    fine = {r: fine_name(r) for r in (f, t)}
    rows = [("chattering", u, 0.0) for u in CONTROLS] + [("chattering", u, T_STEADY) for u in CONTROLS]
    c = Claim(2, CLAIMS[2], RULES[2], ok, summary, rows, [f, t, fine[f], fine[t]])
    growth = {r: [book(fine[r], "chattering", u) / book(r, "chattering", u) for u in CONTROLS] for r in (f, t)}
    fast = [_SYM[u] for u, g in zip(CONTROLS, growth[t]) if g > 1.5]
    slow = [_SYM[u] for u, g in zip(CONTROLS, growth[t]) if g <= 1.5]
    note = (
        f"Halving the step (dt = 1e-3 → {DT_FINE:g} s; the last two columns) changes FTSC's chattering index by a factor "
        f"{_fmt(min(growth[f]))}–{_fmt(max(growth[f]))}: a smooth control, whose total variation converges as dt → 0."
    )
    if fast:
        note += (
            f" TSMC's grows by {'/'.join(_fmt(g) for u, g in zip(CONTROLS, growth[t]) if g > 1.5)} on {', '.join(fast)}: "
            "switching at every step, so its total variation scales like 1/dt"
        )
        note += (
            f"; on {', '.join(slow)} it changes by {'/'.join(_fmt(g) for u, g in zip(CONTROLS, growth[t]) if g <= 1.5)}: "
            "there the visible switching is a slower limit cycle through the cascade (the square wave of Fig. 5), whose rate dt does not set."
            if slow
            else "."
        )
    c.notes.append(note)
    c.notes.append(
        "The whole-run index also counts the genuine 2 m transient, which FTSC makes with larger controls; that is why the "
        f"decision uses t ≥ {T_STEADY:g} s, where both runs are at rest. Both numbers are in the table."
    )
    rt = book.results[t]
    phi_amp = float(np.max(np.abs(rt.attitude[rt.t >= T_STEADY, 0])))
    c.notes.append(
        f"TSMC's switching shows in the flight itself: a roll oscillation of ±{phi_amp:.2g} rad that persists to the end of the run (Fig. 4)."
    )
    c.notes.append(
        "The sign function of TSMC also switches *within* an RK4 step (the controller is evaluated at every stage, docs/semantics.md §9); "
        "the recorded signals, taken at step starts, do not see that part (τz looks constant at rest), so the index is a lower bound for TSMC."
    )
    return c


def _claim3(book: _Book) -> Claim:
    n, d = "case2", "case2-do"
    iae = {r: [book(r, "IAE", ch, T_DISTURBANCE) for ch in POSITION] for r in (n, d)}
    ok = all(b < a for a, b in zip(iae[n], iae[d]))
    ratio = [a / b for a, b in zip(iae[n], iae[d])]
    summary = "IAE over t ≥ {:g} s x/y/z: without DO {} vs with DO {} ({}× lower)".format(
        T_DISTURBANCE,
        "/".join(_fmt(v) for v in iae[n]),
        "/".join(_fmt(v) for v in iae[d]),
        "/".join(f"{v:.3g}" for v in ratio),
    )
    rows = (
        [("IAE", ch, T_DISTURBANCE) for ch in POSITION]
        + [("ISE", ch, T_DISTURBANCE) for ch in POSITION]
        + [("final_error", ch, 0.0) for ch in POSITION]
        + [("settling_time", ch, 0.0) for ch in POSITION]
        + [("effort", u, T_DISTURBANCE) for u in CONTROLS[:3]]
    )
    c = Claim(3, CLAIMS[3], RULES[3], ok, summary, rows, [n, d])
    ry = book.results[d]
    late = ry.t >= ry.t[-1] - 2.0
    amp = np.max(np.abs(ry.error[late, :3]), axis=0)
    note = (
        "Against a perfect rejection: with the DO (kd = 50) a residual remains on the sinusoidal axes — over the last 2 s "
        f"max |e| is {_fmt(amp[0])} / {_fmt(amp[1])} / {_fmt(amp[2])} m on x/y/z — because the observer lags a moving disturbance "
        "(Fig. 12)"
    )
    # what the residual does to the settling times of the table, from the same numbers
    step = _metrics.step_sizes(ry)
    for k, ch in enumerate(POSITION):
        band = schema.SETTLING_BAND * abs(step[k])
        if not amp[k] > band:
            continue
        where = f"{_SYM[ch]} ({_disturbance_text(ry.scenario, ch)})"
        settle = book(d, "settling_time", ch)
        if math.isnan(settle):
            note += f"; {where} ends outside the {BAND} band ({_fmt(band)} m), so its settling time is — (not settled)"
        else:
            note += (
                f"; on {where} the residual exceeds the {BAND} band ({_fmt(band)} m), so {_SYM[ch]} keeps leaving it: "
                f"its settling time of {_fmt(settle)} s is its last exit before the run ends at {_fmt(float(ry.t[-1]))} s, "
                "not a settled response"
            )
    c.notes.append(note + ".")
    eff = [book(d, "effort", u, T_DISTURBANCE) / book(n, "effort", u, T_DISTURBANCE) for u in CONTROLS[:3]]
    more = [f"{_SYM[u]} ({_fmt(x)}×)" for u, x in zip(CONTROLS[:3], eff) if x > 1.05]
    if more:
        c.notes.append(
            f"The price: after t = {T_DISTURBANCE:g} s the DO run spends more control effort on {', '.join(more)}."
        )
    return c


def _disturbance_text(scenario: Any, channel: str) -> str:
    """The disturbance terms of `channel`, as the paper writes them (``4 sin 5t``)."""
    terms = []
    for term in scenario["disturbance"]:
        if term["channel"] != channel:
            continue
        a = _fmt(term["amplitude"])
        if term["kind"] == "sine":
            phase = f" + {_fmt(term['phase'])}" if term["phase"] else ""
            terms.append(
                f"{a} sin({_fmt(term['frequency'])}t{phase})" if phase else f"{a} sin {_fmt(term['frequency'])}t"
            )
        else:
            terms.append(a)
    return " + ".join(terms) or "no disturbance"


# --- theory ---------------------------------------------------------------------------------
def _theory_section(rows: list[dict[str, Any]], run: str) -> str:
    header = [
        "channel",
        "s(0)",
        "T_r1 [s]",
        "t_s sim [s]",
        "s: sim vs T_r1",
        "e(0)",
        "T_r2 [s]",
        "T_r [s]",
        "t_e sim [s]",
        "e: sim vs T_r",
    ]
    body = [
        [
            _SYM[r["channel"]],
            _fmt(r["s0"]),
            _fmt(r["T_r1"]),
            _fmt(r["t_s"]),
            r["s_status"],
            _fmt(r["e0"]),
            _fmt(r["T_r2"]),
            _fmt(r["T_r"]),
            _fmt(r["t_e"]),
            r["e_status"],
        ]
        for r in rows
    ]
    exceed_s = [_SYM[r["channel"]] for r in rows if r["s_status"] == "exceeds bound"]
    exceed_e = [_SYM[r["channel"]] for r in rows if r["e_status"] == "exceeds bound"]
    lines = [
        f"Run `{run}` (FTSC, no DO, so ε = 0). Bounds from docs/semantics.md §13 / the paper's (27), (31), (36) with V0 = s(0)²/2 and e(0)²/2; "
        "simulated times are the first time after which |s| (|e|) stays within 10⁻³ of its initial magnitude "
        "(`ftsc.theory.settling_time_bound`). Full precision in `theory.csv`.",
        "",
        _table(header, body),
        "",
    ]
    if exceed_s:
        lines.append(
            f"**The simulated loop exceeds the reaching-time bound T_r1 on {', '.join(exceed_s)}.** The bound is for the ideal design, "
            "where ṡ is what (23) asks; the paper's control law (25) — which the project runs as printed (docs/semantics.md, Errata) — drops "
            "α ė + βγ|e|^(γ−1) ė from ṡ, and the position group also sees the attitude loop's lag through the decoupling (5). "
            "So (31) is not a valid bound for the loop as simulated."
        )
    if exceed_e:
        lines.append(f"**The tracking error exceeds the total bound T_r on {', '.join(exceed_e)}.**")
    else:
        lines.append(
            "The tracking errors do reach their band before T_r = T_r1 + T_r2 on every channel, but T_r2 (36) is dominated by the slow "
            "tail of the βe^γ term and is loose (on x, y, z it exceeds the 10 s run)."
        )
    return "\n".join(lines)


# --- figures --------------------------------------------------------------------------------
FIGURES: tuple[tuple[str, str, str, str], ...] = (
    # file stem, ftsc.plot function, case, caption
    ("fig03_position_case1", "position", "case1", "Fig. 3 — position tracking, Case I"),
    ("fig04_attitude_case1", "attitude", "case1", "Fig. 4 — attitude, Case I"),
    ("fig05_position_control_case1", "position_control", "case1", "Fig. 5 — position controller outputs, Case I"),
    ("fig06_attitude_control_case1", "attitude_control", "case1", "Fig. 6 — attitude controller outputs, Case I"),
    ("fig07_trajectory_case1", "trajectory", "case1", "Fig. 7 — 3-D trajectory, Case I"),
    ("fig08_position_case2", "position", "case2", "Fig. 8 — position tracking, Case II"),
    ("fig09_attitude_case2", "attitude", "case2", "Fig. 9 — attitude, Case II"),
    ("fig10_position_control_case2", "position_control", "case2", "Fig. 10 — position controller outputs, Case II"),
    ("fig11_attitude_control_case2", "attitude_control", "case2", "Fig. 11 — attitude controller outputs, Case II"),
    ("fig12_disturbance_case2", "disturbance", "case2", "Fig. 12 — disturbance and its estimate, Case II"),
    ("theory_convergence_case1", "convergence", "theory", "|s| and |e| of FTSC (Case I) against the theory bounds"),
)


def _write_figures(
    groups: dict[str, list[Any]],
    bounds: list[dict[str, Any]],
    out: Path,
    formats: Sequence[str],
    dpi: int,
    log: Callable[[str], None],
) -> list[tuple[str, list[Path]]]:
    # every figure is saved and closed at once, so any backend will do (the CLI
    # picks Agg); nothing is shown
    import matplotlib.pyplot as plt

    from . import plot

    written = []
    for stem, fn, case, caption in FIGURES:
        if case == "theory":
            fig = plot.convergence(groups["case1"][0], bounds)
        else:
            fig = getattr(plot, fn)(groups[case], title=caption)
        try:
            paths = plot.save(fig, out / stem, formats=formats, dpi=dpi)
        finally:
            plt.close(fig)
        for p in paths:
            log(f"  figure   {p}")
        written.append((caption, paths))
    return written


# --- the report -------------------------------------------------------------------------------
def _report(
    book: _Book,
    groups: dict[str, list[Any]],
    claims: list[Claim],
    labels: dict[str, str],
    theory_rows: list[dict[str, Any]],
    figures: list[tuple[str, list[Path]]],
    out: Path,
) -> str:
    runs_table = _table(
        ["run", "legend", "controller", "description"],
        [
            [f"`{r.name}`", labels[r.name], str(r.scenario["controller.kind"]), r.scenario["description"]]
            for g in groups.values()
            for r in g
        ],
    )
    claims_table = _table(
        ["#", "claim (paper)", "verdict", "numbers"],
        [[str(c.number), c.statement, f"**{c.verdict}**", c.summary] for c in claims],
    )
    parts = [
        "# Reproduction: Chen, Wang & Hu, *Finite time synergetic control for quadrotor UAV with disturbance compensation*",
        "",
        f"Generated by `ftsc reproduce` (ftsc {_core.__version__}). Every number below is in `metrics.csv` "
        "(columns run, metric, channel, t_from, value; `t_from` > 0 marks a metric over t ≥ t_from only) or `theory.csv`.",
        "",
        "## Runs",
        "",
        runs_table,
        "",
        "TSMC's gains are the defaults of docs/semantics.md §11: the paper gives none. "
        + ("The PID baseline is not in the paper; it is there for context only. " if "case1-pid" in labels else "")
        + "All runs: dt = 1e-3 s, T = 10 s, RK4, initial state zero, set-point [2, 2, 2] m and ψ_d = 0.5 rad (docs/semantics.md §10).",
        "",
        "## The paper's claims",
        "",
        claims_table,
        "",
    ]
    ratio = {1: None, 2: ("case1-tsmc", "case1"), 3: ("case2", "case2-do")}
    for c in claims:
        parts += [f"### Claim {c.number}: {c.statement} — **{c.verdict}**", "", f"Decision rule: {c.rule}.", ""]
        parts += [_claim_table(book, c, labels, ratio[c.number]), ""]
        parts += [f"- {n}" for n in c.notes] + [""]
    parts += [
        "## Theory bounds against the simulation (docs/semantics.md §13)",
        "",
        _theory_section(theory_rows, "case1"),
        "",
    ]
    parts += ["## Figures", ""]
    for caption, paths in figures:
        png = next((p for p in paths if p.suffix == ".png"), paths[0])
        rel = os.path.relpath(png, out)
        parts += [
            f"**{caption}**",
            "",
            f"![{caption}]({rel})" if png.suffix in (".png", ".svg") else f"[{caption}]({rel})",
            "",
        ]
    parts += [
        "## Metric conventions (docs/semantics.md §12)",
        "",
        "IAE = ∫|e|, ISE = ∫e², ITAE = ∫t|e| (absolute t), effort = ∫U², trapezoid rule on the recorded grid; "
        "`overshoot` is how far past the set-point the channel went, in m or rad (not %); "
        f"`settling_time` is the last time |y − y_set| > {BAND} of the step "
        "(— if the run ends outside the band); `chattering` is the total variation Σ|U_{k+1} − U_k| of each control over every step. "
        "Over a window t ≥ t_from the same definitions apply to the samples in the window (`ftsc.metrics.compute(result, t_from=...)`). "
        "φ and θ have no step reference (theirs come from the command filter), so they have no overshoot or settling time.",
        "",
    ]
    return "\n".join(parts)


def reproduce(
    out: str | os.PathLike[str] = "ftsc-out",
    *,
    formats: Sequence[str] | str = ("png",),
    dpi: int = 150,
    figures: bool = True,
    log: Callable[[str], None] | None = print,
) -> Reproduction:
    """Runs the paper's cases (:func:`paper_runs`), writes the figures,
    ``metrics.csv``, ``theory.csv`` and ``report.md`` to `out`, and returns what
    it did (``ftsc reproduce`` on the command line).

    Parameters
    ----------
    out : str or path-like
        The folder to write to (made if missing).
    formats : sequence of str or str
        Figure formats, ``("png",)`` by default; ``"png,pdf,svg"`` also works.
    dpi : int
        Resolution of the PNG figures.
    figures : bool
        False writes the tables and the report only (much faster).
    log : callable or None
        Gets one line per file written (default ``print``; ``None`` for silence).

    Returns
    -------
    Reproduction
        The files, the claims with their verdicts, the runs and the time taken.

    Examples
    --------
    >>> import tempfile, ftsc
    >>> with tempfile.TemporaryDirectory() as tmp:                   # doctest: +SKIP
    ...     rep = ftsc.report.reproduce(tmp, figures=False, log=None)
    >>> [c.verdict for c in rep.claims]                              # doctest: +SKIP
    ['supported', 'supported', 'supported']
    """
    t0 = time.perf_counter()
    say = log or (lambda _msg: None)
    formats = figure_formats(formats)  # before any run, not after the tables are written
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)

    names = paper_runs()
    groups = {case: [simulate(n) for n in runs] for case, runs in names.items()}
    book = _Book()
    for results in groups.values():
        for r in results:
            book.add(r.name, r, (T_DISTURBANCE, T_STEADY))
    for base in ("case1", "case1-tsmc"):
        sc = Scenario.builtin(base)
        fine = sc.replace({"name": fine_name(base), "simulation.dt": DT_FINE})
        book.add(fine.name, simulate(fine), (T_STEADY,))
    labels = {}
    for results in groups.values():
        labels.update(dict(zip((r.name for r in results), run_labels(results))))
    for base in ("case1", "case1-tsmc"):
        labels[fine_name(base)] = f"{labels[base]}, dt = {DT_FINE:g} s"

    claims = [_claim1(book, names["case1"], labels), _claim2(book, labels), _claim3(book)]
    theory_rows = _theory.bound_rows(book.results["case1"])

    files: list[Path] = []
    csv_path = out_dir / "metrics.csv"
    book.write_csv(csv_path)
    files.append(csv_path)
    say(f"  metrics  {csv_path}")
    th_path = out_dir / "theory.csv"
    with th_path.open("w", newline="", encoding="utf-8") as f:
        cols = list(theory_rows[0])
        w = csv.writer(f)
        w.writerow(["run", *cols])
        for row in theory_rows:
            w.writerow(["case1", *(repr(row[c]) if isinstance(row[c], float) else row[c] for c in cols)])
    files.append(th_path)
    say(f"  theory   {th_path}")

    figs = _write_figures(groups, theory_rows, out_dir, formats, dpi, say) if figures else []
    files += [p for _, paths in figs for p in paths]

    report_path = out_dir / "report.md"
    report_path.write_text(_report(book, groups, claims, labels, theory_rows, figs, out_dir), encoding="utf-8")
    files.append(report_path)
    say(f"  report   {report_path}")
    seconds = time.perf_counter() - t0
    return Reproduction(out_dir, files, claims, seconds, book.results)
