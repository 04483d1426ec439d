"""``ftsc.Controller``: the whole control side of a scenario — decoupling (5),
command filter, the FTSC / TSMC / PID law, both disturbance observers, the speed
inverter (7) with saturation — as a stepping object for loops that are not
ftsc's own (docs/loop.md), and :class:`Command`, what it returns.

Between two calls the controller's states (filter, observers, PID integrals)
advance over the interval between their times exactly as sampled control does
(zero-order hold, docs/semantics.md §18), so stepped once per control period of
its scenario, against :class:`ftsc.Plant`, it reproduces ``ftsc.simulate`` of
that scenario bit for bit. ``n`` vehicles run in one call on the core's lanes,
with the GIL released.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from . import _core, schema
from ._vehicles import Vehicles, control_period, rows, vehicle_scenarios
from ._vehicles import threads as _threads
from .errors import ConfigError, DivergenceError, quote
from .scenario import Scenario, ScenarioLike

__all__ = ["REFERENCE_WIDTH", "STATE_LIMIT", "STATE_WIDTH", "Command", "Controller"]

#: Numbers per vehicle of a state, ``[x, y, z, φ, θ, ψ, ẋ, ẏ, ż, φ̇, θ̇, ψ̇]``, and
#: of a reference given by the caller, ``[x, y, z, ẋ, ẏ, ż, ẍ, ÿ, z̈, ψ, ψ̇, ψ̈]``.
STATE_WIDTH = 12
REFERENCE_WIDTH = 12
ROTORS = 4

#: The largest magnitude of a state or measured rotor speed the controller takes:
#: the plant stops a vehicle whose state goes beyond it (docs/semantics.md §21), so
#: no loop of ftsc's is there, and from about 1e154 (where squares overflow) the
#: commands are no longer finite.
STATE_LIMIT = schema.DIVERGENCE_LIMIT


class Command:
    """What :class:`Controller` commands at one instant (read-only numpy arrays).

    For a state given as ``(12,)`` (one vehicle) each array is per vehicle, without
    the vehicle axis (``rotor_speed`` is ``(4,)``, ``thrust`` a number); for a state
    given as ``(n, 12)`` each has the leading axis ``n`` (``(n, 4)``, ``(n,)``).

    Attributes
    ----------
    t : float
        The time of the command (s).
    n : int
        Number of vehicles.
    rotor_speed : ndarray
        ``ω_i = sqrt(max(ω_i², 0))`` of the clamped ``ω_i²`` (rad/s), rotors 1..4:
        the speeds to hold (or the targets of lagging rotors).
    rotor_speed_squared : ndarray
        The clamped ``ω_i²`` of (7) ((rad/s)²): what :class:`ftsc.Plant` holds,
        exactly (it may be negative without saturation).
    thrust : float or ndarray
        Commanded thrust ``U_F`` (N).
    torque : ndarray
        Commanded torques ``[τx, τy, τz]`` (N·m, body axes).
    virtual_control : ndarray
        ``U_p = [Ux, Uy, Uz]`` (m/s², world frame).
    attitude_command : ndarray
        ``[φ_cmd, θ_cmd, ψ_d]`` of the decoupling (5) (rad): the filter's input.
    attitude_ref : ndarray
        ``[φ_d, θ_d, ψ_d]``: the filtered attitude reference the law tracked (rad).
    disturbance_estimate : ndarray
        ``D̂ = [D̂_p, D̂_a]`` of both observers (m/s², rad/s²; zero when off).
    sliding : ndarray
        The manifold ``s`` over x, y, z, φ, θ, ψ.
    error : ndarray
        ``e = X − X_d`` of the measured state over x, y, z, φ, θ, ψ.
    """

    __slots__ = ("_n", "_one", "_raw", "_t")

    def __init__(self, raw: dict[str, np.ndarray], t: float, one: bool):
        self._raw = raw
        self._t = t
        self._one = one
        self._n = len(raw["thrust"])

    def _get(self, name: str) -> Any:
        a = self._raw[name]
        a.flags.writeable = False
        return a[0] if self._one else a

    @property
    def t(self) -> float:
        """The time of the command (s)."""
        return self._t

    @property
    def n(self) -> int:
        """Number of vehicles."""
        return self._n

    @property
    def rotor_speed(self) -> np.ndarray:
        """``ω_i = sqrt(max(ω_i², 0))`` of the clamped ``ω_i²`` (rad/s), rotors 1..4: the speeds
        to hold, or the targets of lagging rotors. ``(4,)`` or ``(n, 4)``.
        """
        return self._get("rotor_speed")

    @property
    def rotor_speed_squared(self) -> np.ndarray:
        """The clamped ``ω_i²`` of (7) ((rad/s)²), what :class:`ftsc.Plant` holds exactly (negative
        values are possible without saturation). ``(4,)`` or ``(n, 4)``.
        """
        return self._get("rotor_speed_squared")

    @property
    def thrust(self) -> Any:
        """Commanded thrust ``U_F`` (N): a number, or ``(n,)``."""
        return self._get("thrust")

    @property
    def torque(self) -> np.ndarray:
        """Commanded torques ``[τx, τy, τz]`` (N·m, body axes): ``(3,)`` or ``(n, 3)``."""
        return self._get("torque")

    @property
    def virtual_control(self) -> np.ndarray:
        """``U_p = [Ux, Uy, Uz]`` (m/s², world frame): ``(3,)`` or ``(n, 3)``."""
        return self._get("virtual_control")

    @property
    def attitude_command(self) -> np.ndarray:
        """``[φ_cmd, θ_cmd, ψ_d]`` of the decoupling (5) (rad), the command filter's input."""
        return self._get("attitude_command")

    @property
    def attitude_ref(self) -> np.ndarray:
        """``[φ_d, θ_d, ψ_d]``, the filtered attitude reference the law tracked (rad)."""
        return self._get("attitude_ref")

    @property
    def disturbance_estimate(self) -> np.ndarray:
        """``D̂ = [D̂_p, D̂_a]`` of both observers (m/s², rad/s²; zero when an observer is off)."""
        return self._get("disturbance_estimate")

    @property
    def sliding(self) -> np.ndarray:
        """The manifold ``s`` over x, y, z, φ, θ, ψ."""
        return self._get("sliding")

    @property
    def error(self) -> np.ndarray:
        """``e = X − X_d`` of the measured state over x, y, z, φ, θ, ψ."""
        return self._get("error")

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field as ``(n, …)`` arrays, whatever the form the state came in.

        Returns
        -------
        dict of str to ndarray
            The command's own arrays (``thrust`` ``(n,)``), not to be changed: what
            :meth:`ftsc.Plant.step` holds.
        """
        return dict(self._raw)

    def __repr__(self) -> str:
        vehicles = "1 vehicle" if self._one else f"{self._n} vehicles"
        return f"<Command t = {self._t:g} s, {vehicles}, rotor speeds {np.array2string(self.rotor_speed, precision=1)}>"


def _time(t: Any) -> float:
    if isinstance(t, bool) or not isinstance(t, numbers.Real):
        raise ConfigError(f"t = {t!r}: must be a number (s)")
    return float(t)


def _finite(raw: dict[str, np.ndarray], t: float, states: np.ndarray) -> None:
    """A :class:`ftsc.DivergenceError` when a command the plant would hold (its
    ``ω²``, thrust, torques) is not finite: the core reports the rotor speed of a
    NaN ``ω²`` as ``sqrt(max(NaN, 0)) = 0``, motors off, which nothing else would
    show."""
    if raw.pop("finite"):  # the core's test of every ω², thrust and torque
        return
    w2, f, tq = raw["rotor_speed_squared"], raw["thrust"], raw["torque"]
    bad = ~(np.isfinite(w2).all(axis=1) & np.isfinite(f) & np.isfinite(tq).all(axis=1))
    vehicles = np.flatnonzero(bad)
    k = int(vehicles[0])
    who = "the vehicle" if len(f) == 1 else f"vehicle {k}"
    if len(vehicles) > 1:
        who += f" (and {len(vehicles) - 1} more)"
    err = DivergenceError(
        f"{who}: the command at t = {t:g} s is not finite (rotor_speed_squared = {quote(w2[k].tolist())}, "
        f"thrust = {quote(float(f[k]))}, torque = {quote(tq[k].tolist())}): the controller's states overflowed, "
        "e.g. over an interval since the previous step too long to discretise; its rotor speeds would read 0 "
        "rad/s. Call reset() before stepping again",
        t=t,
        state=states.reshape(len(f), -1)[k].copy(),
    )
    err.vehicles = vehicles.tolist()
    raise err


class Controller:
    """The control side of a scenario for ``n`` vehicles, stepped by the caller.

    Parameters
    ----------
    scenario : str, path, dict, Scenario, or a list (any sequence) of them
        Anything :func:`ftsc.simulate` takes: its ``[vehicle]`` model, controller,
        observers, actuators and reference are used (the plant, wind and sensors
        are :class:`ftsc.Plant`'s). A list gives one scenario per vehicle (the same
        structure; gains, masses and reference values may differ).
    n : int, optional
        Number of vehicles (default 1; for a list, its length).
    threads : int
        Threads the vehicles' blocks of eight are spread over in each call: 1 (the
        default, the caller's thread), 0 (all cores) or a count. The results are
        the same bits whatever the count.

    Notes
    -----
    ``reset(state)`` starts the controller on a vehicle's true state as
    ``simulate`` does at ``t = 0`` (docs/semantics.md §15). Each ``step(t, state)``
    first advances the filter, observer and PID states over the interval since the
    previous step with that step's inputs held (the exact discretisations of
    sampled control, §18), then evaluates the controller on the measured `state`
    at ``t``. An interval equal (to 1e-9 relative) to the scenario's control period
    uses that period's discretisation; others are discretised for their own length
    (the last one is kept for reuse). See docs/loop.md for the conventions.
    """

    def __init__(self, scenario: ScenarioLike | Vehicles, n: int | None = None, *, threads: int = 1):
        scs, _ = vehicle_scenarios(scenario, n)
        self._threads = _threads(threads)
        jsons = [s.to_json() for s in scs]
        self._core = _core.ControllerStepper(jsons, self._threads)
        self._scenarios = scs
        self._n = len(scs)
        self._t: float | None = None

    # --- what it is -----------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of vehicles."""
        return self._n

    @property
    def threads(self) -> int:
        """The threads each call runs on (1: the caller's; 0: all cores)."""
        return self._threads

    @property
    def scenario(self) -> Scenario:
        """The scenario of vehicle 0."""
        return self._scenarios[0]

    @property
    def scenarios(self) -> list[Scenario]:
        """One scenario per vehicle."""
        return list(self._scenarios)

    @property
    def period(self) -> float | None:
        """The scenario's control period (s), or None when it has no
        ``simulation.control_rate`` (then every interval is discretised for its
        own length)."""
        return control_period(self._scenarios[0])

    @property
    def rotors_lag(self) -> bool:
        """Whether the scenario's rotors lag (``actuators.time_constant > 0``): then
        pass the measured rotor speeds to :meth:`step`, which the observers need."""
        return self._core.rotors_lag

    @property
    def t(self) -> float | None:
        """The time of the last step (or of the reset); None before the first reset."""
        return self._t

    # --- stepping -------------------------------------------------------------------
    def reset(self, state: Any, t: float = 0.0) -> Command:
        """Starts over at `t` from the vehicles' **true** `state`.

        Parameters
        ----------
        state : array_like
            ``(12,)`` for one vehicle or ``(n, 12)``: ``[x, y, z, φ, θ, ψ, ẋ, ẏ, ż,
            φ̇, θ̇, ψ̇]`` (world position and velocity, z up; ZYX Euler angles and
            their rates).
        t : float
            The start time (s).

        Returns
        -------
        Command
            The initial command: the filter is put at rest on it, ``D̂ = 0``,
            ``∫e = 0`` (docs/semantics.md §15). Its ``rotor_speed`` is where
            lagging rotors start (``Plant.reset(rotor_speed=...)``).

        Raises
        ------
        ConfigError
            For a state of the wrong shape, not finite or beyond ±1e12
            (:data:`STATE_LIMIT`), a time not finite; the controller is then
            unchanged.
        DivergenceError
            When the initial command is not finite (see :meth:`step`).
        """
        t = _time(t)
        y, batched = rows("state", state, self._n, STATE_WIDTH)
        raw = self._core.reset(t, y)
        self._t = t
        _finite(raw, t, y)
        return Command(raw, t, not batched)

    def step(self, t: float, state: Any, reference: Any = None, rotor_speed: Any = None) -> Command:
        """The command at `t` for the measured `state`.

        Parameters
        ----------
        t : float
            Time (s): at least the reset time for the first step, then strictly
            greater than the previous step's.
        state : array_like
            The measured state, ``(12,)`` or ``(n, 12)`` (as in :meth:`reset`). The
            returned arrays have the vehicle axis exactly when `state` has it.
        reference : array_like, optional
            ``(12,)`` or ``(n, 12)``: ``[x, y, z, ẋ, ẏ, ż, ẍ, ÿ, z̈, ψ, ψ̇, ψ̈]``
            (m, m/s, m/s², rad, rad/s, rad/s²), replacing the scenario's reference
            at `t`. Default: the scenario's reference sampled at `t`.
        rotor_speed : array_like, optional
            ``(4,)`` or ``(n, 4)``: the rotor speeds measured at `t` (rad/s, >= 0).
            With lagging rotors the observers see the wrench these produce (§8,
            §16); without it they assume the rotors are at the commanded speeds.
            Ignored when the rotors do not lag.

        Returns
        -------
        Command

        Raises
        ------
        ConfigError
            Naming the argument and the element: a shape that is not one of the
            above, a value not finite, a state or rotor speed beyond ±1e12
            (:data:`STATE_LIMIT`, the range of the plant's state,
            docs/semantics.md §21), a negative rotor speed, a `t` not after the
            previous step's (or before the reset's), or no reset yet. The
            controller is then unchanged.
        DivergenceError
            When the command comes out not finite (its ``rotor_speed_squared``,
            ``thrust`` or ``torque``), e.g. after an interval far too long for the
            discretisations (``t`` of 1e200 s after 0): the core would report its
            rotor speeds as 0 rad/s. ``.t`` is `t`, ``.state`` the measured state
            of the first such vehicle, ``.vehicles`` all of them. The step has been
            taken (:attr:`t` is `t`) and the controller's states are not finite:
            :meth:`reset` it.
        """
        t = _time(t)
        y, batched = rows("state", state, self._n, STATE_WIDTH)
        r = None if reference is None else rows("reference", reference, self._n, REFERENCE_WIDTH)[0]
        w = None if rotor_speed is None else rows("rotor_speed", rotor_speed, self._n, ROTORS)[0]
        raw = self._core.step(t, y, r, w)
        self._t = t
        _finite(raw, t, y)
        return Command(raw, t, not batched)

    def __repr__(self) -> str:
        kind = self._scenarios[0]["controller.kind"]
        period = self.period
        rate = f"{1.0 / period:g} Hz" if period else "no control rate"
        t = "not reset" if self._t is None else f"t = {self._t:g} s"
        return f"<Controller {self._scenarios[0].name!r} ({kind}, {rate}): {self._n} vehicle(s), {t}>"
