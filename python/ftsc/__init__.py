"""ftsc — finite-time synergetic control (FTSC) of quadrotor UAVs.

A Rust core (plant, controllers, observers, RK4) behind a small Python front:

>>> import ftsc
>>> res = ftsc.simulate("case2-do")
>>> res.position[-1]                      # doctest: +SKIP
array([2.001, 1.973, 2.008])
>>> res.metrics["IAE"]                    # doctest: +SKIP

See ``docs/scenario.md`` for the scenario format and SPEC.md for the semantics.
"""

from __future__ import annotations

from . import _core
from .errors import ConfigError, DivergenceError, FtscError
from .result import LABELS, SIGNALS, SimResult, load
from .scenario import Scenario, scenarios
from .simulation import simulate
from .batch import MonteCarloResult, choice, load_montecarlo, monte_carlo, normal, relative, uniform
from . import metrics, plot, report, theory
from .metrics import compare

__version__ = _core.__version__

__all__ = [
    "simulate",
    "monte_carlo",
    "MonteCarloResult",
    "load_montecarlo",
    "uniform",
    "normal",
    "relative",
    "choice",
    "metrics",
    "compare",
    "plot",
    "theory",
    "report",
    "Scenario",
    "scenarios",
    "SimResult",
    "load",
    "SIGNALS",
    "LABELS",
    "ConfigError",
    "DivergenceError",
    "FtscError",
    "__version__",
]
