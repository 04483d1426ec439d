"""Type stubs of the Rust extension module ``ftsc._core``."""

from typing import Any

import numpy as np
import numpy.typing as npt

SIGNALS: list[tuple[str, int]]
N_COLUMNS: int
CHANNELS: list[str]
CONTROLS: list[str]
__version__: str

def simulate(scenario_json: str, record: bool = True) -> dict[str, Any]:
    """Runs one scenario; returns ``{"data": (rows, N_COLUMNS) float64 array,
    "metrics": {name: (6,) float64 array}, "steps": int}``. Raises
    ``ftsc.errors.ConfigError`` or ``ftsc.errors.DivergenceError``."""

def validate(scenario_json: str) -> str:
    """Validates a scenario and returns its canonical JSON."""

def defaults() -> str:
    """Default values as JSON: ``{"scenario", "controller": {"ftsc", "tsmc"}, "disturbance"}``."""

def paper_scenario(name: str) -> str:
    """One of the paper's runs as built in Rust, as JSON."""
