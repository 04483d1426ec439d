"""``ftsc.Recorder``: results from any loop. It records rows of the signals
``simulate`` records (docs/semantics.md §12) from a :class:`ftsc.Plant`, a
:class:`ftsc.Command` and anything the caller gives, and turns them into
:class:`ftsc.SimResult` objects with the same metrics, ``plot()``,
``ftsc.compare``, ``to_pandas()``, ``save()`` and ``ftsc.load`` (docs/loop.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core, schema
from ._vehicles import Vehicles, rows, scalars, vehicle_scenarios
from .controller import STATE_WIDTH, Command, Controller
from .errors import ConfigError
from .plant import Plant
from .result import SimResult
from .scenario import Scenario, ScenarioLike

__all__ = ["Recorder"]

_TIME = schema.SIGNALS[0][0]
_WIDTHS = dict(schema.SIGNALS)
_OFFSETS: dict[str, int] = {}
_col = 0
for _name, _width in schema.SIGNALS:
    _OFFSETS[_name] = _col
    _col += _width


def _state_signals() -> list[tuple[str, int]]:
    """The signals after ``t`` that make up a state, in its order (docs/semantics.md §12)."""
    out, width = [], 0
    for name, w in schema.SIGNALS[1:]:
        if width == STATE_WIDTH:
            break
        out.append((name, w))
        width += w
    return out


_STATE = _state_signals()
#: Controller signals a Command carries under the recorded signal's name.
_FROM_COMMAND = ("attitude_ref", "virtual_control", "disturbance_estimate", "sliding")
#: What the rotors apply.
_APPLIED = ("thrust", "torque", "rotor_speed")


class _References:
    """The scenarios' reference at any time, exactly as the core samples it: the
    controller evaluated on a zero state has the error ``e = 0 − P_d`` and the
    attitude command ``[·, ·, ψ_d]``, so ``P_d = 0 − e`` bit for bit."""

    def __init__(self, scenarios: list[Scenario]):
        self._core = _core.ControllerStepper([s.to_json() for s in scenarios])
        self._zero = np.zeros((len(scenarios), STATE_WIDTH))

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``P_d(t)`` ``(n, 3)`` and ``ψ_d(t)`` ``(n,)``."""
        c = self._core.reset(t, self._zero)
        return 0.0 - c["error"][:, :3], c["attitude_command"][:, 2]


class Recorder:
    """Rows of a loop, one per :meth:`record`, for ``n`` vehicles.

    Parameters
    ----------
    source : Plant, Controller, scenario, or list of scenarios
        What is recorded: a :class:`ftsc.Plant` (its vehicles and seeds), a
        :class:`ftsc.Controller` (its vehicles), or anything :func:`ftsc.simulate`
        takes (one scenario per vehicle in a list).
    n : int, optional
        Number of vehicles when `source` is a scenario (default 1).

    Examples
    --------
    >>> plant, ctrl = ftsc.Plant("case2-do"), ftsc.Controller("case2-do")  # doctest: +SKIP
    >>> rec = ftsc.Recorder(plant)                                         # doctest: +SKIP
    >>> cmd = ctrl.reset(plant.state)                                      # doctest: +SKIP
    >>> while plant.t < 10.0:                                              # doctest: +SKIP
    ...     cmd = ctrl.step(plant.t, plant.measured)
    ...     rec.record(plant, cmd)          # the row at plant.t, before the step
    ...     plant.step(cmd)
    >>> res = rec.result()                  # a SimResult: metrics, plot(), save()  # doctest: +SKIP
    """

    def __init__(self, source: Plant | Controller | ScenarioLike | Vehicles, n: int | None = None):
        self._plant: Plant | None = None
        if isinstance(source, Plant):
            self._scenarios = source.scenarios
            self._plant = source
        elif isinstance(source, Controller):
            self._scenarios = source.scenarios
        else:
            self._scenarios, _ = vehicle_scenarios(source, n)
        if isinstance(source, (Plant, Controller)) and n is not None and n != len(self._scenarios):
            raise ConfigError(f"n = {n!r}: the source has {len(self._scenarios)} vehicle(s)")
        self._n = len(self._scenarios)
        self._references: _References | None = None
        self._rows: list[tuple[float, dict[str, np.ndarray], tuple[bool, bool]]] = []
        self._kept: list[np.ndarray | None] = []
        self._references_at: tuple[list[np.ndarray], list[np.ndarray]] = ([], [])
        self._t_last: float | None = None

    @property
    def n(self) -> int:
        """Number of vehicles."""
        return self._n

    def __len__(self) -> int:
        """Rows recorded so far."""
        return len(self._rows)

    def _reference(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if self._references is None:
            self._references = _References(self._scenarios)
        return self._references.at(t)

    def _given(self, name: str, value: Any) -> np.ndarray:
        if name == "state":
            return rows(name, value, self._n, STATE_WIDTH)[0]
        width = _WIDTHS[name]
        if width == 1:
            return scalars(name, value, self._n)[0]
        return rows(name, value, self._n, width)[0]

    def record(self, plant: Plant | None = None, command: Command | None = None, **signals: Any) -> None:
        """Records one row at ``t``.

        Call it where ``simulate`` records: at a control instant, after the
        controller has computed `command` and before ``plant.step(command)``. Each
        signal of :data:`ftsc.SIGNALS` comes from, in this order:

        1. a keyword argument of that name (``(w,)`` for one vehicle or ``(n, w)``;
           ``state=`` gives the four state signals at once, ``t=`` the time);
        2. `command` (a :class:`ftsc.Command`): ``attitude_ref``,
           ``virtual_control``, ``disturbance_estimate``, ``sliding``;
        3. `plant`: ``t``, the true state, the ``disturbance``, and the ``thrust``,
           ``torque`` and ``rotor_speed`` applied under `command`
           (:meth:`ftsc.Plant.applied`; without a command, under the command the
           plant holds, :meth:`ftsc.Plant.inputs`);
        4. the scenario's reference at ``t`` for ``position_ref`` and ``ψ_d`` (the
           third ``attitude_ref``), sampled exactly as the core does;
        5. without a plant, `command`'s own thrust, torques and rotor speeds;

        and is NaN otherwise. Vehicles the plant marks as diverged are not
        recorded any more.

        Parameters
        ----------
        plant : Plant, optional
            The plant, before it is stepped (its time, state and inputs).
        command : Command, optional
            The controller's command at this instant.
        **signals : array_like
            Signals by name (``t=``, ``state=``, ``virtual_control=``, …), which
            take precedence over `command` and `plant`.

        Raises
        ------
        ConfigError
            For an unknown signal, an array of the wrong shape, no time, or a time
            not after the previous row's.
        """
        unknown = sorted(set(signals) - set(_WIDTHS) - {"state"})
        if unknown:
            raise ConfigError(f"record(): unknown signal(s) {unknown}; known: state, {', '.join(_WIDTHS)}")
        if plant is not None and not isinstance(plant, Plant):
            raise ConfigError(f"plant = {plant!r}: must be an ftsc.Plant (or give t= and state=)")
        if command is not None and not isinstance(command, Command):
            raise ConfigError(f"command = {command!r}: must be an ftsc.Command")
        for what in (plant, command):
            if what is not None and what.n != self._n:
                raise ConfigError(f"record(): {type(what).__name__} of {what.n} vehicle(s), the recorder has {self._n}")
        if plant is not None and self._plant is None:
            self._plant = plant  # its seeds and divergence go into the results
        n = self._n
        if _TIME in signals:
            t = float(np.asarray(signals.pop(_TIME), dtype=np.float64))
        elif plant is not None:
            t = plant.t
        else:
            raise ConfigError("record(): give a plant or t=")
        if not np.isfinite(t) or (self._t_last is not None and not t > self._t_last):
            raise ConfigError(f"t = {t}: must be finite and after the previous row's t = {self._t_last}")
        # the row's signals as (n,) or (n, width) arrays, assembled in result()
        row: dict[str, np.ndarray] = {}
        if plant is not None:
            row["state"] = plant._core.state()
            inputs = plant._inputs()  # the plant's own arrays, never changed: no copies
            row["disturbance"] = inputs["disturbance"]
            applied = plant._applied(command.arrays()) if command is not None else inputs
            for name in _APPLIED:
                row[name] = applied[name]
        if command is not None:
            raw = command.arrays()
            for name in _FROM_COMMAND if plant is not None else _FROM_COMMAND + _APPLIED:
                row[name] = raw[name]
        for name, value in signals.items():
            width = STATE_WIDTH if name == "state" else _WIDTHS[name]
            got = self._given(name, value)
            row[name] = got.reshape(n) if width == 1 else got.reshape(n, width).copy()
        # the reference, sampled in result(), where neither given nor commanded
        reference = "position_ref" not in row, "attitude_ref" not in row
        self._rows.append((t, row, reference))
        self._kept.append(~np.reshape(plant.diverged, n) if plant is not None and plant._any_diverged else None)
        self._t_last = t

    def _sampled_references(self) -> tuple[np.ndarray, np.ndarray]:
        """``P_d`` ``(rows, n, 3)`` and ``ψ_d`` ``(rows, n)`` at every recorded time
        (NaN where the row did not ask for it), sampled once."""
        done = len(self._references_at[0])
        if done < len(self._rows):
            pos, yaw = [], []
            for t, _, (position, attitude) in self._rows[done:]:
                if position or attitude:
                    p, y = self._reference(t)
                else:
                    p, y = np.full((self._n, 3), np.nan), np.full(self._n, np.nan)
                pos.append(p)
                yaw.append(y)
            self._references_at = (self._references_at[0] + pos, self._references_at[1] + yaw)
        return np.array(self._references_at[0]), np.array(self._references_at[1])

    def _scenario_of(self, vehicle: int) -> Scenario:
        if self._plant is not None:
            return self._plant.scenario_of(vehicle)
        return self._scenarios[vehicle]

    def result(self, vehicle: int = 0) -> SimResult:
        """The rows of vehicle `vehicle` as a :class:`ftsc.SimResult`.

        Parameters
        ----------
        vehicle : int
            The vehicle's index, ``0 <= vehicle < n``.

        Returns
        -------
        SimResult
            Built by :meth:`ftsc.SimResult.from_arrays`, with the metrics of
            docs/semantics.md §12 over the recorded rows (the chattering index too,
            so it equals the core's only when every RK4 step is recorded). If the
            recorded plant marked the vehicle as diverged, ``success`` is False and
            ``message`` says when.

        Raises
        ------
        ConfigError
            For a vehicle index out of range.
        """
        if not 0 <= vehicle < self._n:
            raise ConfigError(f"vehicle = {vehicle}: must be in [0, {self._n})")
        kept = np.array([True if k is None else k[vehicle] for k in self._kept], dtype=bool)
        rows_kept = [r for r, k in zip(self._rows, kept) if k]
        count = len(rows_kept)
        data = np.full((count, len(schema.COLUMNS)), np.nan)
        data[:, _OFFSETS[_TIME]] = [t for t, _, _ in rows_kept]
        if count:
            position_ref, yaw = self._sampled_references()
            need = np.array([r for _, _, r in rows_kept], dtype=bool)
            at = _OFFSETS["position_ref"]
            data[need[:, 0], at : at + 3] = position_ref[kept][need[:, 0], vehicle]
            data[need[:, 1], _OFFSETS["attitude_ref"] + 2] = yaw[kept][need[:, 1], vehicle]
        for name in ("state", *_WIDTHS):
            where = [k for k, (_, row, _) in enumerate(rows_kept) if name in row]
            if not where:
                continue
            values = np.array([rows_kept[k][1][name] for k in where])[:, vehicle].reshape(len(where), -1)
            at = _OFFSETS[_STATE[0][0]] if name == "state" else _OFFSETS[name]
            data[where, at : at + values.shape[1]] = values
        signals = {
            name: data[:, _OFFSETS[name]] if w == 1 else data[:, _OFFSETS[name] : _OFFSETS[name] + w]
            for name, w in schema.SIGNALS
        }
        success, message = True, ""
        if self._plant is not None:
            diverged_at = float(np.reshape(self._plant.diverged_at, self._n)[vehicle])
            if not np.isnan(diverged_at):
                success, message = False, f"diverged at t = {diverged_at:g} s"
        return SimResult.from_arrays(self._scenario_of(vehicle), signals, success=success, message=message)

    def results(self) -> list[SimResult]:
        """:meth:`result` of every vehicle.

        Returns
        -------
        list of SimResult
            One per vehicle, in order.
        """
        return [self.result(i) for i in range(self._n)]

    def __repr__(self) -> str:
        return f"<Recorder: {self._n} vehicle(s), {len(self)} rows>"
