"""What the Rust core says about the scenario format and the results, read once.

The core builds this from its own types and constants (``_core.schema()``); no
other module of the Python front spells channel names, metric names, statuses,
allowed string values, plant-override keys or the constants of the semantics
again. See ``docs/semantics.md`` for what they mean.
"""

from __future__ import annotations

import json
from typing import Any

from . import _core

__all__ = [
    "ALIASES",
    "BLOCK",
    "CHANNELS",
    "CHOICES",
    "COLUMNS",
    "CONTROLS",
    "CONTROL_METRICS",
    "DIVERGENCE_LIMIT",
    "FREE_LENGTH_LISTS",
    "LABELS",
    "MAX_RECORD_BYTES",
    "MAX_WAYPOINTS",
    "METRICS",
    "OK",
    "PLANT_OVERRIDES",
    "SETTLING_BAND",
    "SIGNALS",
    "STATUS",
    "SYMBOLS",
    "TABLE_LISTS",
    "UNITS",
    "metric_channels",
    "metric_columns",
]

_SCHEMA: dict[str, Any] = json.loads(_core.schema())

#: Recorded signals and their widths, in column order.
SIGNALS: tuple[tuple[str, int], ...] = tuple((s["name"], int(s["width"])) for s in _SCHEMA["signals"])
#: Flat column names of a recording (``t``, ``position.x``, …, ``sliding.psi``).
COLUMNS: tuple[str, ...] = tuple(_SCHEMA["columns"])
#: Tracking channels (x, y, z, φ, θ, ψ) and control channels (Ux … τz).
CHANNELS: tuple[str, ...] = tuple(_SCHEMA["channels"])
CONTROLS: tuple[str, ...] = tuple(_SCHEMA["controls"])
#: Metric names, in the core's order; those over the control channels.
METRICS: tuple[str, ...] = tuple(m["name"] for m in _SCHEMA["metrics"])
CONTROL_METRICS: frozenset[str] = frozenset(m["name"] for m in _SCHEMA["metrics"] if m["over"] == "controls")
#: Outcome of a run in a batch.
STATUS: tuple[str, ...] = tuple(_SCHEMA["status"])
#: The status of a run that finished: the core lists the statuses by their code,
#: and code 0 is a finished run.
OK: str = STATUS[0]
#: Vehicle parameters that ``[plant]`` may override (model mismatch).
PLANT_OVERRIDES: tuple[str, ...] = tuple(_SCHEMA["plant_overrides"])
#: Allowed values of the string-valued fields (``*`` stands for a list index).
CHOICES: dict[str, tuple[str, ...]] = {k: tuple(v) for k, v in _SCHEMA["choices"].items()}
#: Accepted aliases of string values, per field: ``{"reference.kind": {"circle": "helix"}}``.
ALIASES: dict[str, dict[str, str]] = {k: dict(v) for k, v in _SCHEMA["aliases"].items()}
#: Arrays of tables (``[[disturbance]]``, ``[[wind.gusts]]``).
TABLE_LISTS: tuple[str, ...] = tuple(_SCHEMA["table_lists"])
#: Arrays whose length is the user's (waypoints).
FREE_LENGTH_LISTS: tuple[str, ...] = tuple(_SCHEMA["free_length_lists"])
#: Width of the settling band, as a fraction of the step.
SETTLING_BAND: float = float(_SCHEMA["settling_band"])
#: A run has diverged when a state component is non-finite or exceeds this.
DIVERGENCE_LIMIT: float = float(_SCHEMA["divergence_limit"])
#: Most waypoints a reference may have.
MAX_WAYPOINTS: int = int(_SCHEMA["max_waypoints"])
#: Runs per vector block of a metrics-only batch (docs/semantics.md §22).
BLOCK: int = int(_SCHEMA["block"])
#: The largest recording of one run, in bytes (docs/semantics.md §23).
MAX_RECORD_BYTES: int = int(_SCHEMA["max_record_bytes"])

#: Per signal, the symbol and the unit of each channel.
SYMBOLS: dict[str, tuple[str, ...]] = {s["name"]: tuple(s["symbols"]) for s in _SCHEMA["signals"]}
UNITS: dict[str, tuple[str, ...]] = {s["name"]: tuple(s["units"]) for s in _SCHEMA["signals"]}
#: Channel labels with units, e.g. ``"x [m]"``.
LABELS: dict[str, tuple[str, ...]] = {
    name: tuple(f"{sym} [{unit}]" if unit else sym for sym, unit in zip(SYMBOLS[name], UNITS[name])) for name in SYMBOLS
}


def metric_channels(metric: str) -> tuple[str, ...]:
    """The channels a metric is over.

    Parameters
    ----------
    metric : str
        A name of :data:`METRICS`.

    Returns
    -------
    tuple of str
        :data:`CONTROLS` for the control metrics (effort, chattering), else
        :data:`CHANNELS`.

    Examples
    --------
    >>> metric_channels("IAE")
    ('x', 'y', 'z', 'phi', 'theta', 'psi')
    """
    return CONTROLS if metric in CONTROL_METRICS else CHANNELS


def metric_columns() -> tuple[str, ...]:
    """Flat metric columns of a batch table.

    Returns
    -------
    tuple of str
        ``IAE.x`` … ``chattering.tau_z``: every metric of :data:`METRICS` on each
        of its channels, in the core's order.

    Examples
    --------
    >>> metric_columns()[:2], len(metric_columns())
    (('IAE.x', 'IAE.y'), 48)
    """
    return tuple(f"{m}.{c}" for m in METRICS for c in metric_channels(m))
