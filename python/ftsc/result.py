"""Results of a run: named signals with time first, labels, metrics, status,
conversion to pandas, saving to and loading from ``.npz``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, schema
from . import metrics as _metrics
from .errors import ConfigError, FileFormatError, one_line, quote
from .errors import name as named
from .labels import metric_unit
from .plot import overview
from .scenario import Scenario
from .table import Table

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    import pandas
    import xarray
    from matplotlib.figure import Figure

__all__ = ["KEY_METRICS", "LABELS", "SIGNALS", "SimResult", "channel_coords", "channel_dim", "load"]

#: Recorded signals and their widths, labels and flat column names (from the core).
SIGNALS, LABELS, COLUMNS = schema.SIGNALS, schema.LABELS, schema.COLUMNS
#: The metrics a result's one-line ``repr`` and a batch's display show over x, y,
#: z: how well the run tracked and when it settled (the rest: ``metrics``).
KEY_METRICS = ("IAE", "settling_time")


class SimResult:
    """One run. Signals are numpy arrays with time first (``t`` is ``(n,)``,
    ``position`` is ``(n, 3)``, …); see :data:`SIGNALS` and :data:`LABELS`.

    ``success`` is False for a run that diverged (it then holds what was recorded
    before) and ``message`` says why; ``metrics`` maps a metric name
    (docs/semantics.md §12) to an
    array over the channels ``x, y, z, φ, θ, ψ`` (``IAE``, ``ISE``, ``ITAE``,
    ``final_error``, ``overshoot``, ``settling_time``) or the controls
    ``Ux, Uy, Uz, τx, τy, τz`` (``effort``, ``chattering``).

    Results come from :func:`ftsc.simulate`, :meth:`from_arrays` (a loop of your
    own) or :func:`ftsc.load`; the constructor is theirs.

    Parameters
    ----------
    data : array_like
        ``(rows, len(COLUMNS))``: the flat recording, time first (read-only after).
    metrics : dict of str to array_like
        Metric name → values over its channels.
    scenario : Scenario
        What was run.
    steps : int
        RK4 steps the run took.
    step, set_point : array_like, optional
        ``(6,)``: the step ``set-point − initial`` per tracking channel and the
        final set-point (NaN where none).
    success : bool
        Whether the run finished.
    message : str
        Why not (default: ``"ok"`` or ``"did not finish"``).
    warning : str, optional
        Why the numbers are doubtful (docs/semantics.md §25).

    Raises
    ------
    ValueError
        When `data` is not ``(rows, len(COLUMNS))``.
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

        Raises
        ------
        ValueError
            For an unknown signal, no ``t``, a ``t`` not strictly increasing, or
            a signal of another shape than ``(rows,)`` / ``(rows, width)``.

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
    def tilt(self) -> np.ndarray:
        """The angle between the body's thrust axis and the vertical,
        ``arccos(cos φ cos θ)`` in degrees, ``(n,)``. Past 90° the thrust points
        down: the vehicle has flipped (a run that does so may still finish ``ok``,
        with a finite state)."""
        c = np.cos(self.attitude[:, 0]) * np.cos(self.attitude[:, 1])
        return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))

    @property
    def max_tilt(self) -> float:
        """The largest :attr:`tilt` over the recorded rows (degrees; NaN without rows)."""
        return float(self.tilt.max()) if len(self) else float("nan")

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self.scenario.name

    def __len__(self) -> int:
        return self.data.shape[0]

    # --- display ------------------------------------------------------------------
    def _status(self) -> str:
        status = schema.OK if self.success else f"FAILED: {self.message}"
        # finished is not flown: a flip finishes with a finite state too
        return status + (f", flipped (tilt up to {self.max_tilt:.0f}°)" if self.max_tilt > 90.0 else "")

    def _span(self) -> str:
        if not len(self):
            return "no samples"
        return f"{len(self)} samples, t = {self.t[0]:g}…{self.t[-1]:g} s"

    def _key_metrics(self) -> list[tuple[str, str]]:
        """``(metric, "x/y/z values unit")`` of :data:`KEY_METRICS` over the
        position channels (those the result has)."""
        x = schema.CHANNELS[0]
        return [
            (m, "/".join(f"{v:.4g}" for v in self.metrics[m][:3]) + f" {metric_unit(m, x)}")
            for m in KEY_METRICS
            if m in self.metrics
        ]

    def __repr__(self) -> str:
        """One line: name, controller, samples and time span, status, and the
        :data:`KEY_METRICS` of x/y/z."""
        kind = self.scenario["controller.kind"]
        metrics = "; ".join(f"{m} x/y/z {v}" for m, v in self._key_metrics())
        warning = "; numerically doubtful" if self.warning else ""
        return f"<SimResult {self.name!r} ({kind}): {self._span()}, {self._status()}{warning}; {metrics}>"

    def _repr_html_(self) -> str:
        """Jupyter's display: name and status, the scenario's main fields, the
        samples, the steps, the warning if any, and the metrics table; escaped."""
        from . import _html

        rows: list[tuple[str, object]] = [("samples", self._span()), ("RK4 steps", self.steps)]
        if not self.success:
            rows.append(("message", self.message))
        if self.warning:
            rows.append(("warning", self.warning))
        parts = [_html.facts(rows), self.metrics_table()._repr_html_()]
        sections = [("scenario", _html.facts(self.scenario._summary()))]
        return _html.block("SimResult", self.name, self._status(), self.success, parts, sections)

    # --- conversions --------------------------------------------------------------
    def to_pandas(self) -> pandas.DataFrame:
        """A DataFrame indexed by ``t`` with one column per channel.

        Returns
        -------
        pandas.DataFrame
            Columns ``position.x``, ``attitude.phi``, ``rotor_speed.1``, …;
            ``attrs["scenario"]`` is the scenario's name.

        Raises
        ------
        ImportError
            Without pandas, naming the extra to install (``ftsc[pandas]``).
        """
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover
            raise ImportError("to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        df = pd.DataFrame(self.data[:, 1:], columns=list(COLUMNS[1:]), index=pd.Index(self.t, name="t"))
        df.attrs["scenario"] = self.scenario.name
        return df

    def to_xarray(self) -> xarray.Dataset:
        """The signals as an xarray Dataset over time.

        Returns
        -------
        xarray.Dataset
            One variable per signal (:data:`SIGNALS`): ``(t,)`` for one value a
            sample (``thrust``), else ``(t, dim)`` with the channels along
            ``axis`` (x, y, z: position, velocity, the references' and
            controls' xyz), ``angle`` (phi, theta, psi), ``rotor`` (1 … 4) or
            ``channel`` (x … psi: disturbance, its estimate, sliding), so
            ``ds.position.sel(axis="z")``. Each variable's ``attrs`` hold its
            ``units``, ``long_name`` and channel ``symbols``; the Dataset's, the
            scenario's name and JSON, ``success`` (0/1), ``message``, ``steps``
            and ``warning``. The values are copies of the result's arrays.

        Raises
        ------
        ImportError
            Without xarray, naming the extra to install (``ftsc[xarray]``).
        """
        xr = _xarray("SimResult.to_xarray()")
        time = SIGNALS[0][0]
        variables = {name: _variable(name, (time,), getattr(self, name)) for name, _ in SIGNALS if name != time}
        coords = {time: (time, np.array(self.t), _attrs(time)), **channel_coords()}
        ds = xr.Dataset(variables, coords=coords)
        ds.attrs.update(
            scenario=self.scenario.name,
            scenario_json=self.scenario.to_json(),
            success=int(self.success),
            message=self.message,
            steps=self.steps,
            warning=self.warning or "",
        )
        return ds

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
        """The full-run metrics as a table.

        Returns
        -------
        Table
            One row per metric (index ``"metric"``), one column per channel index
            ``"x/Ux"`` … ``"psi/tau_z"`` (the tracking channel of the tracking
            metrics, the control channel of the control metrics).
        """
        names = [m for m in schema.METRICS if m in self.metrics]
        columns = {
            f"{a}/{b}": [float(self.metrics[m][k]) for m in names]
            for k, (a, b) in enumerate(zip(self.channels, self.controls))
        }
        return Table(columns, index=names, index_name="metric")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the result, its metrics and its scenario to a ``.npz`` file that
        :func:`ftsc.load` reads back (and whose scenario can be re-run).

        Parameters
        ----------
        path : str or path
            The file; ``.npz`` is appended when it has another suffix.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(p.suffix + ".npz") if p.suffix else p.with_suffix(".npz")
        np.savez_compressed(
            p,
            data=self.data,
            columns=np.array(COLUMNS),
            # the [montecarlo] table too, so that the scenario loads back equal
            scenario=np.array(json.dumps(self.scenario.to_dict())),
            status=np.array(
                json.dumps(
                    {"success": self.success, "message": self.message, "steps": self.steps, "warning": self.warning}
                )
            ),
            step=self.step,
            set_point=self.set_point,
            # mypy matches a **dict against numpy's keyword allow_pickle: bool too; no key here is allow_pickle
            **{f"metric.{k}": v for k, v in self.metrics.items()},  # type: ignore[arg-type]
        )
        return p

    def plot(self, **kwargs: Any) -> Figure:
        """An overview figure (position, attitude, controls).

        Parameters
        ----------
        **kwargs
            Those of :func:`ftsc.plot.overview`: ``title``, ``t_range``,
            ``figsize``, ``actuators``, ``fig``, ``ax``.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.
        """
        return overview(self, **kwargs)


def _xarray(what: str) -> Any:
    """The xarray module, or an ImportError naming the extra that installs it."""
    try:
        import xarray
    except ImportError as e:
        raise ImportError(f"{what} needs xarray: pip install 'ftsc[xarray]'") from e
    return xarray


def _channels(signal: str) -> list[str]:
    """A signal's channel names as in its flat columns (``x, y, z``, ``phi, theta,
    psi``, ``1 … 4``): ASCII, for ``.sel(axis="x")``."""
    return [c.split(".", 1)[1] for c in COLUMNS if c.startswith(signal + ".")]


#: The xarray dimension of a signal's channels, by their names: signals with the
#: same channels share one (position, velocity, the controls: ``axis``).
_DIMS = {
    tuple(schema.CHANNELS[:3]): "axis",
    tuple(schema.CHANNELS[3:]): "angle",
    ("1", "2", "3", "4"): "rotor",
    tuple(schema.CHANNELS): "channel",
}


def channel_dim(signal: str) -> str | None:
    """The xarray dimension of a signal's channels.

    Parameters
    ----------
    signal : str
        A name of :data:`SIGNALS`.

    Returns
    -------
    str or None
        ``axis`` (x, y, z), ``angle`` (phi, theta, psi), ``rotor`` (1 … 4),
        ``channel`` (the six tracking channels), else ``<signal>_channel``; None
        for a signal of one value (``t``, ``thrust``).
    """
    names = tuple(_channels(signal))
    if not names:
        return None
    return _DIMS.get(names, f"{signal}_channel")


def _attrs(signal: str) -> dict[str, str]:
    """A signal's ``units`` (one, or per channel when they differ), ``long_name``
    and channel ``symbols``."""
    units = schema.UNITS[signal]
    if len(set(units)) == 1:
        unit = units[0]
    else:
        unit = ", ".join(f"{c}: {u}" for c, u in zip(_channels(signal), units))
    return {"units": unit, "long_name": signal.replace("_", " "), "symbols": ", ".join(schema.SYMBOLS[signal])}


def _variable(signal: str, lead: tuple[str, ...], values: np.ndarray) -> tuple[Any, ...]:
    """An xarray variable ``(dims, data, attrs)`` of `signal`: the `lead` axes,
    then its channel axis (:func:`channel_dim`) if it has channels."""
    dim = channel_dim(signal)
    return ((*lead, dim) if dim else lead, np.array(values), _attrs(signal))


def channel_coords(signals: Any = None) -> dict[str, tuple[str, list[Any]]]:
    """The channel coordinates of `signals` (default: all of :data:`SIGNALS`).

    Parameters
    ----------
    signals : iterable of str, optional
        Signal names.

    Returns
    -------
    dict
        ``{"axis": ("axis", ["x", "y", "z"]), "rotor": ("rotor", [1, 2, 3, 4]), …}``
        for the dimensions those signals use.
    """
    out: dict[str, tuple[str, list[Any]]] = {}
    for name, _ in SIGNALS:
        dim = channel_dim(name)
        if dim and (signals is None or name in signals):
            names = _channels(name)
            values: list[Any] = [int(c) for c in names] if all(c.isdigit() for c in names) else names
            out[dim] = (dim, values)
    return out


def read_npz(
    path: str | os.PathLike[str], limits: dict[str, tuple[int, ...]], other: tuple[int, ...] | None = None
) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file, each checked before it is read.

    Parameters
    ----------
    path : str or path
        The file.
    limits : dict of str to tuple of int
        Per array name, its number of axes and the most elements each may have
        (-1: no limit of its own).
    other : tuple of int, optional
        The same for the names not in `limits`; without it, such an array (of a
        later version, say) may have at most 2^16 elements. Every array must fit
        its entry in the zip file, so a header that claims more than the file
        holds is refused before memory is taken.

    Returns
    -------
    dict of str to ndarray

    Raises
    ------
    FileFormatError
        Naming the file: not readable, not an ``.npz`` archive, pickled objects
        (never loaded), an array larger than its limit or its entry.
    """
    import zipfile

    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path = {quote(path)}: must be a path to an .npz file")
    p = Path(path)
    where = named(p)
    if not p.is_file():
        raise FileFormatError(f"{where}: " + ("is a directory, not a file" if p.is_dir() else "no such file"))
    out: dict[str, np.ndarray] = {}
    try:
        with zipfile.ZipFile(p) as z:
            # the other kind of ftsc file: say which reader takes it
            names = {i.filename.removesuffix(".npy") for i in z.infolist()}
            if "__meta__" in names and "__meta__" not in limits:
                raise FileFormatError(
                    f"{where}: a Monte Carlo table (MonteCarloResult.save): read it with ftsc.load_montecarlo"
                )
            if {"data", "columns", "scenario"} <= names and "columns" not in limits:
                raise FileFormatError(f"{where}: a run (SimResult.save): read it with ftsc.load")
            for info in z.infolist():
                name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
                shown = quote(name)
                with z.open(info) as f:
                    version = np.lib.format.read_magic(f)
                    if version == (1, 0):
                        shape, _, dtype = np.lib.format.read_array_header_1_0(f)
                    else:
                        shape, _, dtype = np.lib.format.read_array_header_2_0(f)
                if dtype.hasobject:
                    raise FileFormatError(f"{where}: array {shown} holds Python objects, which ftsc never loads")
                limit = limits.get(name, other)
                size = float(np.prod(shape, dtype=np.float64))  # a float: no overflow on a crafted shape
                if limit is None:
                    if size > 2**16:
                        raise FileFormatError(f"{where}: array {shown} of shape {shape} is not one ftsc reads")
                elif len(shape) != len(limit):
                    raise FileFormatError(f"{where}: array {shown} of shape {shape}: must have {len(limit)} axes")
                elif any(0 <= m < k for k, m in zip(shape, limit)):
                    raise FileFormatError(f"{where}: array {shown} of shape {shape} is larger than allowed {limit}")
                if size * dtype.itemsize > info.file_size:
                    raise FileFormatError(f"{where}: array {shown} claims more data than the file holds")
            with np.load(p, allow_pickle=False) as arrays:
                for name in arrays.files:
                    out[name] = arrays[name]
    except FileFormatError:
        raise
    except Exception as e:
        # a damaged archive or .npy header can fail in zipfile, zlib, numpy's header
        # parser (ast, tokenize) or the reading itself: whichever, the file is unreadable
        raise FileFormatError(f"{where}: not an .npz file ftsc can read ({type(e).__name__}: {one_line(e)})") from None
    return out


def _text(where: str, arrays: dict[str, np.ndarray], name: str) -> str:
    a = arrays[name]
    if a.shape != () or a.dtype.kind != "U":
        raise FileFormatError(f"{where}: {name!r} must be one string, not an array of {a.dtype} of shape {a.shape}")
    return str(a)


def _json(where: str, text: str, name: str) -> Any:
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as e:
        raise FileFormatError(f"{where}: {name!r} is not valid JSON ({one_line(e)})") from None


def _floats(where: str, arrays: dict[str, np.ndarray], name: str, shape: tuple[int, ...]) -> np.ndarray:
    a = arrays[name]
    if a.dtype.kind not in "fiu" or a.shape != shape:
        raise FileFormatError(f"{where}: {name!r} must be numbers of shape {shape}, not {a.dtype} of shape {a.shape}")
    return a.astype(np.float64)


def load(path: str | os.PathLike[str]) -> SimResult:
    """Reads a result written by :meth:`SimResult.save`.

    Parameters
    ----------
    path : str or path
        The ``.npz`` file.

    Returns
    -------
    SimResult
        As saved: signals, metrics, scenario (its ``[montecarlo]`` table too),
        status and numerical warning.

    Raises
    ------
    FileFormatError
        (a :class:`ftsc.ConfigError`) naming the file and what is wrong with it:
        not an ``.npz`` file, an array missing or of the wrong shape or type,
        columns of another version, a scenario or status that does not parse.
        Pickled objects are never loaded.
    """
    where = named(path)
    width = len(COLUMNS)
    rows = schema.MAX_RECORD_BYTES // (8 * width)
    limits = {
        "data": (rows, width),
        "columns": (width,),
        "scenario": (),
        "status": (),
        "step": (len(schema.CHANNELS),),
        "set_point": (len(schema.CHANNELS),),
        **{f"metric.{m}": (len(schema.metric_channels(m)),) for m in schema.METRICS},
    }
    z = read_npz(path, limits)
    missing = [k for k in ("data", "columns", "scenario", "status") if k not in z]
    if missing:
        raise FileFormatError(f"{where}: not a result saved by SimResult.save (no {', '.join(map(repr, missing))})")
    got = tuple(str(c) for c in z["columns"].ravel())
    if z["columns"].dtype.kind != "U" or got != COLUMNS:
        if len(got) != len(COLUMNS):
            what = f"{len(got)} columns, this version's results have {len(COLUMNS)}"
        else:
            k = next(i for i, (a, b) in enumerate(zip(got, COLUMNS)) if a != b)
            what = f"column {k} is {quote(got[k])}, this version's is {COLUMNS[k]!r}"
        raise FileFormatError(f"{where}: its columns do not match this version's ({what})")
    data = z["data"]
    if data.ndim != 2 or data.shape[1] != width or data.dtype.kind not in "fiu":
        raise FileFormatError(
            f"{where}: 'data' must be numbers of shape (rows, {width}), not {data.dtype} {data.shape}"
        )
    data = data.astype(np.float64)
    t = data[:, 0]
    if len(t) and not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise FileFormatError(f"{where}: the time column of 'data' must be finite and strictly increasing")
    try:
        scenario = Scenario(_json(where, _text(where, z, "scenario"), "scenario"))
    except FileFormatError:
        raise
    except ConfigError as e:
        raise FileFormatError(f"{where}: its scenario: {e}") from None
    status = _json(where, _text(where, z, "status"), "status")
    kinds = {"success": bool, "message": str, "steps": int}
    if not isinstance(status, dict) or any(type(status.get(k)) is not v for k, v in kinds.items()):
        raise FileFormatError(
            f'{where}: \'status\' must be {{"success": bool, "message": str, "steps": int}}, not {quote(status)}'
        )
    if status["steps"] < 0:
        raise FileFormatError(f"{where}: 'status' has steps = {status['steps']} < 0")
    # files written before the warning was saved have no "warning"
    warning = status.get("warning")
    if warning is not None and type(warning) is not str:
        raise FileFormatError(f"{where}: 'status' has warning = {quote(warning)}, not a string or null")
    metrics = {}
    for m in schema.METRICS:
        key = f"metric.{m}"
        if key in z:
            metrics[m] = _floats(where, z, key, (len(schema.metric_channels(m)),))
    absent = [m for m in schema.METRICS if m not in metrics]
    if absent and len(absent) < len(schema.METRICS):
        raise FileFormatError(f"{where}: metrics {', '.join(absent)} are missing (the file has the others)")
    shape6 = (len(schema.CHANNELS),)
    step = _floats(where, z, "step", shape6) if "step" in z else None
    set_point = _floats(where, z, "set_point", shape6) if "set_point" in z else None
    return SimResult(
        data,
        metrics,
        scenario,
        steps=status["steps"],
        step=step,
        set_point=set_point,
        success=status["success"],
        message=status["message"],
        warning=warning,
    )
