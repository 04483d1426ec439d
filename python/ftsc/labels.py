"""Every display label of the front: channel labels with units, their TeX forms
for figures, units of metrics and of scenario fields, and legend labels of runs.

Symbols and units of the recorded signals come from the core (:mod:`ftsc.schema`);
this module turns them into what figures (:mod:`ftsc.plot`), the report
(:mod:`ftsc.report`) and the command line print. It adds only what the core does
not know: how a metric's unit follows from its channel's, and the units of
scenario fields.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Sequence
from typing import Any

from . import schema

__all__ = [
    "CHANNEL_SYMBOLS",
    "CHANNEL_UNITS",
    "CONTROL_SYMBOLS",
    "CONTROL_UNITS",
    "FIELD_UNITS",
    "LABELS",
    "METRIC_UNITS",
    "TEX_LABELS",
    "TEX_SYMBOLS",
    "TIME_LABEL",
    "channel_unit",
    "column_label",
    "field_unit",
    "metric_unit",
    "panel_label",
    "run_labels",
    "tex",
    "tex_symbol",
]

#: Per signal, each channel's symbol with its unit, e.g. ``"x [m]"`` (from the core).
LABELS: dict[str, tuple[str, ...]] = schema.LABELS

# The signals whose channels are the tracking channels (x … ψ) and the control
# channels (Ux … τz) of the metrics, in the core's order (docs/semantics.md §12).
_TRACKED = ("position", "attitude")
_CONTROLLED = ("virtual_control", "torque")

#: Tracking and control channel → Unicode symbol (``"phi"`` → ``"φ"``, ``"tau_x"`` → ``"τx"``).
CHANNEL_SYMBOLS: dict[str, str] = dict(zip(schema.CHANNELS, sum((schema.SYMBOLS[s] for s in _TRACKED), ())))
CONTROL_SYMBOLS: dict[str, str] = dict(zip(schema.CONTROLS, sum((schema.SYMBOLS[s] for s in _CONTROLLED), ())))
#: Tracking and control channel → unit (``"x"`` → ``"m"``, ``"tau_x"`` → ``"N·m"``).
CHANNEL_UNITS: dict[str, str] = dict(zip(schema.CHANNELS, sum((schema.UNITS[s] for s in _TRACKED), ())))
CONTROL_UNITS: dict[str, str] = dict(zip(schema.CONTROLS, sum((schema.UNITS[s] for s in _CONTROLLED), ())))

#: How each metric's unit follows from its channel's unit ``{u}``
#: (docs/semantics.md §12: IAE = ∫|e| dt, ISE = ∫e² dt, ITAE = ∫t|e| dt, …).
METRIC_UNITS: dict[str, str] = {
    "IAE": "{u}·s",
    "ISE": "{u}²·s",
    "ITAE": "{u}·s²",
    "final_error": "{u}",
    "overshoot": "{u}",
    "settling_time": "s",
    "effort": "{u}²·s",
    "chattering": "{u}",
}

#: Units of vehicle parameters (``[vehicle]`` and its ``[plant]`` overrides).
_VEHICLE_UNITS = {
    "m": "kg",
    "L": "m",
    "g": "m/s²",
    "kF": "N/(rad/s)²",
    "kM": "N·m/(rad/s)²",
    "Ix": "kg·m²",
    "Iy": "kg·m²",
    "Iz": "kg·m²",
}
#: Units of scenario fields by path (``*`` stands for an array or list index).
FIELD_UNITS: dict[str, str] = {
    **{f"vehicle.{k}": u for k, u in _VEHICLE_UNITS.items()},
    **{f"plant.{k}": u for k, u in _VEHICLE_UNITS.items()},
    "simulation.dt": "s",
    "simulation.duration": "s",
    "initial.position.*": "m",
    "initial.velocity.*": "m/s",
    "initial.attitude.*": "rad",
    "initial.attitude_rate.*": "rad/s",
    "reference.position.*": "m",
    "reference.yaw": "rad",
    "wind.mean.*": "m/s",
}

# --- TeX (matplotlib mathtext) ----------------------------------------------------------
_GREEK = {
    "φ": r"\phi",
    "θ": r"\theta",
    "ψ": r"\psi",
    "τ": r"\tau",
    "ω": r"\omega",
}
_ACCENTS = {"\u0307": r"\dot", "\u0302": r"\hat"}
_UNIT_TEX = {"²": "$^2$", "³": "$^3$", "·": r"$\cdot$"}


def _tex_letter(base: str, accents: str) -> str:
    out = _GREEK.get(base, base)
    for mark in accents:
        out = f"{_ACCENTS[mark]}{{{out}}}"
    return out


def tex_symbol(symbol: str) -> str:
    """A Unicode channel symbol of the core as mathtext, without dollars:
    the first letter (with its accents) is the base, the rest its subscript
    (``"τx"`` → ``r"\\tau_x"``, ``"dφ"`` → ``r"d_\\phi"``, ``"D̂x"`` → ``r"\\hat{D}_x"``,
    ``"φ̇"`` → ``r"\\dot{\\phi}"``, ``"x_d"`` → ``"x_d"``)."""
    chars = list(unicodedata.normalize("NFD", symbol))  # "ẋ" → "x" + combining dot
    base = chars.pop(0)
    accents = ""
    while chars and unicodedata.combining(chars[0]):
        accents += chars.pop(0)
    rest = "".join(chars).removeprefix("_")
    head = _tex_letter(base, accents)
    if not rest:
        return head
    sub = "".join(_GREEK.get(c, c) for c in rest)
    return f"{head}_{sub}" if len(rest) == 1 else f"{head}_{{{sub}}}"


def tex(text: str) -> str:
    """A Unicode unit (or any text with ², ³, ·) in mathtext: ``"m/s²"`` → ``"m/s$^2$"``."""
    out = "".join(_UNIT_TEX.get(c, c) for c in text)
    return out.replace("$$", "")  # adjacent math runs merge: "$^2$$\cdot$" → "$^2\cdot$"


#: Per signal, each channel's TeX symbol (without dollars).
TEX_SYMBOLS: dict[str, tuple[str, ...]] = {name: tuple(map(tex_symbol, syms)) for name, syms in schema.SYMBOLS.items()}
#: Per signal, each channel's axis label for figures, e.g. ``"$x$ [m]"``.
TEX_LABELS: dict[str, tuple[str, ...]] = {
    name: tuple(f"${s}$ [{tex(u)}]" if u else f"${s}$" for s, u in zip(TEX_SYMBOLS[name], schema.UNITS[name]))
    for name in schema.SYMBOLS
}
#: The time axis: ``"$t$ [s]"``.
TIME_LABEL: str = TEX_LABELS[schema.SIGNALS[0][0]][0]


def panel_label(signal: str, *, tex_units: bool = True) -> str:
    """The label of a panel showing every channel of `signal`: its name and,
    when its channels share one, the unit (``"virtual control [m/s$^2$]"``)."""
    units = set(schema.UNITS[signal])
    name = signal.replace("_", " ")
    if len(units) != 1:
        return name
    (unit,) = units
    return f"{name} [{tex(unit) if tex_units else unit}]"


# --- units of channels, metrics and fields ---------------------------------------------------
def channel_unit(channel: str) -> str:
    """The unit of a tracking or control channel (``"psi"`` → ``"rad"``)."""
    if channel in CHANNEL_UNITS:
        return CHANNEL_UNITS[channel]
    return CONTROL_UNITS[channel]


def _power(unit: str, p: str) -> str:
    # a compound unit is raised whole: (m/s²)², (N·m)²
    return f"({unit}){p}" if any(c in unit for c in "/·") else f"{unit}{p}"


def metric_unit(metric: str, channel: str) -> str:
    """The unit of `metric` on `channel` (``("ISE", "x")`` → ``"m²·s"``,
    ``("effort", "tau_x")`` → ``"(N·m)²·s"``)."""
    u = channel_unit(channel)
    template = METRIC_UNITS[metric]
    if "{u}²" in template:
        return template.replace("{u}²", _power(u, "²"))
    return template.format(u=u)


def field_unit(path: str) -> str | None:
    """The unit of a scenario field (``"plant.m"`` → ``"kg"``), None if unknown."""
    key = ".".join("*" if p.isdigit() else p for p in path.split("."))
    return FIELD_UNITS.get(key)


def column_label(column: str, *, tex_units: bool = False) -> str:
    """A Monte Carlo column with its unit where it is known: a metric column
    (``"IAE.x"`` → ``"IAE.x [m·s]"``) or a varied field (``"plant.m [kg]"``).
    With `tex_units` the unit is mathtext, for figures."""
    metric, _, channel = column.partition(".")
    unit = None
    if metric in METRIC_UNITS and channel in schema.metric_channels(metric):
        unit = metric_unit(metric, channel)
    else:
        unit = field_unit(column)
    if unit is None:
        return column
    return f"{column} [{tex(unit) if tex_units else unit}]"


# --- runs ------------------------------------------------------------------------------------
def _short_label(result: Any) -> str:
    sc = result.scenario
    kind = str(sc["controller.kind"]).upper()
    observers = sc["observer"]
    return f"{kind} + DO" if any(o["enabled"] for o in observers.values()) else kind


def run_labels(results: Sequence[Any]) -> list[str]:
    """Short, distinct legend labels for runs.

    Parameters
    ----------
    results : sequence of SimResult

    Returns
    -------
    list of str
        The controller (``FTSC``, ``TSMC``, ``PID``; ``+ DO`` with an observer on)
        when that tells the runs apart, else the run names (made unique with
        ``#2``, ``#3``, … if need be).
    """
    short = [_short_label(r) for r in results]
    labels = short if len(set(short)) == len(short) else [r.name for r in results]
    seen: dict[str, int] = {}
    out = []
    for lab in labels:
        seen[lab] = seen.get(lab, 0) + 1
        out.append(lab if seen[lab] == 1 else f"{lab} #{seen[lab]}")
    return out
