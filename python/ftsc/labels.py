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
    r"""A Unicode channel symbol of the core as mathtext, without dollars: the
    first letter (with its accents) is the base, the rest its subscript.

    Parameters
    ----------
    symbol : str
        A symbol of :data:`ftsc.schema` (Greek letters, combining dots, ``_d``).

    Returns
    -------
    str

    Examples
    --------
    >>> tex_symbol("φ̇")
    '\\dot{\\phi}'
    >>> tex_symbol("x_d")
    'x_d'
    >>> tex_symbol("τx"), tex_symbol("dφ"), tex_symbol("D̂x")
    ('\\tau_x', 'd_\\phi', '\\hat{D}_x')
    """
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
    """A Unicode unit (or any text with ², ³, ·) in mathtext.

    Parameters
    ----------
    text : str

    Returns
    -------
    str

    Examples
    --------
    >>> tex("m/s²")
    'm/s$^2$'
    """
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
    """The label of a panel showing every channel of `signal`: its name and, when
    its channels share one, the unit.

    Parameters
    ----------
    signal : str
        A name of :data:`ftsc.SIGNALS`.
    tex_units : bool
        The unit in mathtext (for figures) or plain Unicode.

    Returns
    -------
    str

    Examples
    --------
    >>> panel_label("virtual_control")
    'virtual control [m/s$^2$]'
    >>> panel_label("virtual_control", tex_units=False)
    'virtual control [m/s²]'
    """
    units = set(schema.UNITS[signal])
    name = signal.replace("_", " ")
    if len(units) != 1:
        return name
    (unit,) = units
    return f"{name} [{tex(unit) if tex_units else unit}]"


# --- units of channels, metrics and fields ---------------------------------------------------
def channel_unit(channel: str) -> str:
    """The unit of a tracking or control channel.

    Parameters
    ----------
    channel : str
        ``x``, ``y``, ``z``, ``phi``, ``theta``, ``psi``, ``Ux``, …, ``tau_z``.

    Returns
    -------
    str

    Examples
    --------
    >>> channel_unit("psi")
    'rad'
    """
    if channel in CHANNEL_UNITS:
        return CHANNEL_UNITS[channel]
    return CONTROL_UNITS[channel]


def _power(unit: str, p: str) -> str:
    # a compound unit is raised whole: (m/s²)², (N·m)²
    return f"({unit}){p}" if any(c in unit for c in "/·") else f"{unit}{p}"


def metric_unit(metric: str, channel: str) -> str:
    """The unit of `metric` on `channel`.

    Parameters
    ----------
    metric : str
        A name of :data:`ftsc.metrics.METRICS`.
    channel : str
        One of the metric's channels.

    Returns
    -------
    str

    Examples
    --------
    >>> metric_unit("ISE", "x")
    'm²·s'
    >>> metric_unit("effort", "tau_x")
    '(N·m)²·s'
    """
    u = channel_unit(channel)
    template = METRIC_UNITS[metric]
    if "{u}²" in template:
        return template.replace("{u}²", _power(u, "²"))
    return template.format(u=u)


def field_unit(path: str) -> str | None:
    """The unit of a scenario field.

    Parameters
    ----------
    path : str
        A field path, as ``Scenario.replace`` takes it.

    Returns
    -------
    str or None
        None if the unit is not known.

    Examples
    --------
    >>> field_unit("plant.m")
    'kg'
    """
    key = ".".join("*" if p.isdigit() else p for p in path.split("."))
    return FIELD_UNITS.get(key)


def column_label(column: str, *, tex_units: bool = False) -> str:
    """A Monte Carlo column with its unit where it is known: a metric column or a
    varied field.

    Parameters
    ----------
    column : str
        A column of ``MonteCarloResult.table``.
    tex_units : bool
        The unit in mathtext, for figures.

    Returns
    -------
    str

    Examples
    --------
    >>> column_label("IAE.x")
    'IAE.x [m·s]'
    >>> column_label("plant.m")
    'plant.m [kg]'
    >>> column_label("status")
    'status'
    """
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
