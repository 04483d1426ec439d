"""Results of a run: named signals with time first, labels, metrics, status,
conversion to pandas, saving to and loading from ``.npz``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, schema
from . import metrics as _metrics
from .plot import overview
from .scenario import Scenario
from .table import Table

__all__ = ["LABELS", "SIGNALS", "SimResult", "load"]

#: Recorded signals and their widths, labels and flat column names (from the core).
SIGNALS, LABELS, COLUMNS = schema.SIGNALS, schema.LABELS, schema.COLUMNS


class SimResult:
    """One run. Signals are numpy arrays with time first (``t`` is ``(n,)``,
    ``position`` is ``(n, 3)``, …); see :data:`SIGNALS` and :data:`LABELS`.

    ``success`` is False for a run that diverged (it then holds what was recorded
    before) and ``message`` says why; ``metrics`` maps a metric name
    (docs/semantics.md §12) to an
    array over the channels ``x, y, z, φ, θ, ψ`` (``IAE``, ``ISE``, ``ITAE``,
    ``final_error``, ``overshoot``, ``settling_time``) or the controls
    ``Ux, Uy, Uz, τx, τy, τz`` (``effort``, ``chattering``).
    """

    t: np.ndarray
    position: np.ndarray
    attitude: np.ndarray
    velocity: np.ndarray
    attitude_rate: np.ndarray
    position_ref: np.ndarray
    attitude_ref: np.ndarray
    virtual_control: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    rotor_speed: np.ndarray
    disturbance: np.ndarray
    disturbance_estimate: np.ndarray
    sliding: np.ndarray

    labels = LABELS
    channels: tuple[str, ...] = schema.CHANNELS
    controls: tuple[str, ...] = schema.CONTROLS

    def __init__(
        self,
        data: np.ndarray,
        metrics: dict[str, np.ndarray],
        scenario: Scenario,
        *,
        steps: int,
        step: Any = None,
        set_point: Any = None,
        success: bool = True,
        message: str = "",
        warning: str | None = None,
    ):
        data = np.asarray(data, dtype=np.float64)
        if data.ndim != 2 or data.shape[1] != len(COLUMNS):
            raise ValueError(f"data must be (rows, {len(COLUMNS)}), not {data.shape}")
        data.setflags(write=False)
        self.data = data
        col = 0
        for name, width in SIGNALS:
            view = data[:, col] if width == 1 else data[:, col : col + width]
            setattr(self, name, view)
            col += width
        self.metrics = {k: np.asarray(v, dtype=np.float64) for k, v in metrics.items()}
        self.scenario = scenario
        self.steps = int(steps)
        #: The step ``set-point − initial`` per tracking channel and the final
        #: set-point (NaN where the reference has none), as the core used them.
        self.step = np.full(6, np.nan) if step is None else np.asarray(step, dtype=np.float64).reshape(6)
        self.set_point = np.full(6, np.nan) if set_point is None else np.asarray(set_point, dtype=np.float64).reshape(6)
        self.success = bool(success)
        self.message = message or (schema.OK if success else "did not finish")
        #: Why the results are numerically doubtful (a step that does not resolve a
        #: fast mode, docs/semantics.md §25), or None.
        self.warning = warning

    @classmethod
    def _from_core(cls, raw: dict[str, Any], scenario: Scenario, success: bool = True, message: str = "") -> SimResult:
        return cls(
            raw["data"],
            raw["metrics"],
            scenario,
            steps=raw["steps"],
            step=raw["step"],
            set_point=raw["set_point"],
            success=success,
            message=message,
            warning=raw.get("warning"),
        )

    @classmethod
    def from_arrays(
        cls,
        scenario: Scenario,
        signals: dict[str, Any] | None = None,
        *,
        steps: int | None = None,
        success: bool = True,
        message: str = "",
        **kwargs: Any,
    ) -> SimResult:
        """A result from signals recorded anywhere (a user's loop,
        :class:`ftsc.Recorder`), with the metrics of a ``simulate`` result.

        Parameters
        ----------
        scenario : Scenario
            What was run: its reference gives the step-response set-points.
        signals : dict of str to array_like, optional
            Signal name (:data:`SIGNALS`) → ``(rows,)`` or ``(rows, width)`` array;
            ``t`` is required, strictly increasing. A signal left out is NaN.
        steps : int, optional
            RK4 steps the run took (default: ``t[-1] / dt`` rounded).
        success, message
            As for a ``simulate`` result.
        **kwargs
            More signals, by name.

        Returns
        -------
        SimResult
            Its ``metrics`` are :func:`ftsc.metrics.compute` of the recorded rows
            (docs/semantics.md §12; the chattering index sums over the recorded rows
            only, which equals the core's only when every integration step is
            recorded). The step of each set-point channel is ``set-point − y(0)``
            with ``y(0)`` the first recorded row, the set-points those the core
            uses for the scenario's reference (``_core.step_response``).
        """
        given = {**(signals or {}), **kwargs}
        widths = dict(SIGNALS)
        unknown = sorted(set(given) - set(widths))
        if unknown:
            raise ValueError(f"unknown signal(s) {unknown}; known: {', '.join(widths)}")
        time = SIGNALS[0][0]
        if time not in given:
            raise ValueError(f"from_arrays() needs the signal {time!r}")
        t = np.asarray(given[time], dtype=np.float64)
        if t.ndim != 1 or (len(t) > 1 and not np.all(np.diff(t) > 0)):
            raise ValueError(f"{time} must be a strictly increasing (rows,) array")
        rows = len(t)
        data = np.full((rows, len(COLUMNS)), np.nan)
        col = 0
        for name, width in SIGNALS:
            if name in given:
                v = np.asarray(given[name], dtype=np.float64)
                want = (rows,) if width == 1 else (rows, width)
                if v.shape != want and not (width == 1 and v.shape == (rows, 1)):
                    raise ValueError(f"signal {name!r} has shape {v.shape}, not {want}")
                data[:, col : col + width] = v.reshape(rows, width)
            col += width
        step, set_point = _core.step_response(scenario.to_json())
        if steps is None:
            steps = round(float(t[-1]) / float(scenario["simulation.dt"])) if rows else 0
        res = cls(data, {}, scenario, steps=steps, step=step, set_point=set_point, success=success, message=message)
        if rows:
            # the step from where this run started, which need not be [initial]
            y0 = np.concatenate([res.position[0], res.attitude[0]])
            res.step = np.where(np.isnan(res.set_point), np.nan, res.set_point - y0)
            res.metrics = _metrics.compute(res, recompute=True)
        else:
            res.metrics = {m: np.full(len(schema.CHANNELS), np.nan) for m in schema.METRICS}
        return res

    # --- derived signals ----------------------------------------------------------
    @property
    def error(self) -> np.ndarray:
        """Tracking error ``e = X − X_d`` over x, y, z, φ, θ, ψ, ``(n, 6)``."""
        return np.hstack([self.position - self.position_ref, self.attitude - self.attitude_ref])

    @property
    def name(self) -> str:
        return self.scenario.name

    def __len__(self) -> int:
        return self.data.shape[0]

    def __repr__(self) -> str:
        status = schema.OK if self.success else f"FAILED: {self.message}"
        return f"<SimResult {self.name!r}: {len(self)} samples, t = 0…{self.t[-1] if len(self) else float('nan'):g} s, {status}>"

    # --- conversions --------------------------------------------------------------
    def to_pandas(self):
        """A DataFrame indexed by ``t`` with one column per channel
        (``position.x``, ``attitude.phi``, ``rotor_speed.1``, …). Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover
            raise ImportError("to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        df = pd.DataFrame(self.data[:, 1:], columns=list(COLUMNS[1:]), index=pd.Index(self.t, name="t"))
        df.attrs["scenario"] = self.scenario.name
        return df

    def compute_metrics(self, t_from: float | None = None, t_to: float | None = None) -> dict[str, np.ndarray]:
        """The metrics over a window ``t_from <= t <= t_to`` of the recorded samples
        (without one, copies of :attr:`metrics`); see :func:`ftsc.metrics.compute`.

        Parameters
        ----------
        t_from, t_to : float, optional
            The window; either end may be left open.

        Returns
        -------
        dict of str to ndarray
            ``{name: array(6)}`` per metric, over its channels.
        """
        return _metrics.compute(self, t_from, t_to)

    def metrics_table(self) -> Table:
        """The full-run metrics as a :class:`ftsc.table.Table`: one row per metric
        (index ``"metric"``), one column per channel index ``"x/Ux"`` … ``"psi/tau_z"``
        (the tracking channel of the tracking metrics, the control channel of the
        control metrics)."""
        names = [m for m in schema.METRICS if m in self.metrics]
        columns = {
            f"{a}/{b}": [float(self.metrics[m][k]) for m in names]
            for k, (a, b) in enumerate(zip(self.channels, self.controls))
        }
        return Table(columns, index=names, index_name="metric")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the result, its metrics and its scenario to a ``.npz`` file that
        :func:`ftsc.load` reads back (and whose scenario can be re-run)."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(p.suffix + ".npz") if p.suffix else p.with_suffix(".npz")
        np.savez_compressed(
            p,
            data=self.data,
            columns=np.array(COLUMNS),
            scenario=np.array(self.scenario.to_json()),
            status=np.array(json.dumps({"success": self.success, "message": self.message, "steps": self.steps})),
            step=self.step,
            set_point=self.set_point,
            **{f"metric.{k}": v for k, v in self.metrics.items()},
        )
        return p

    def plot(self, **kwargs: Any):
        """An overview figure (position, attitude, controls): :func:`ftsc.plot.overview`."""
        return overview(self, **kwargs)


def load(path: str | os.PathLike[str]) -> SimResult:
    """Reads a result written by :meth:`SimResult.save`."""
    with np.load(Path(path), allow_pickle=False) as z:
        columns = tuple(str(c) for c in z["columns"])
        if columns != COLUMNS:
            raise ValueError(f"{path}: columns {columns} do not match this version's {COLUMNS}")
        scenario = Scenario(json.loads(str(z["scenario"])))
        status = json.loads(str(z["status"]))
        metrics = {k[len("metric.") :]: z[k] for k in z.files if k.startswith("metric.")}
        step = z["step"] if "step" in z.files else None
        set_point = z["set_point"] if "set_point" in z.files else None
        return SimResult(
            z["data"],
            metrics,
            scenario,
            steps=status["steps"],
            step=step,
            set_point=set_point,
            success=status["success"],
            message=status["message"],
        )
