"""``ftsc.Plant``: the vehicle side of a scenario — model (4) or the rigid body,
rotors with lag and limits, drag, disturbances, wind and turbulence, sensors — as
a stepping object for loops that are not ftsc's own (docs/loop.md).

A step holds a command (a :class:`ftsc.Command`, rotor speeds, or thrust and
torques) for a duration, integrated by RK4 at the scenario's ``dt`` on the
plant's own clock ``t = k dt``; the sensors draw one sample per step. Stepped once
per control period against :class:`ftsc.Controller`, it reproduces
``ftsc.simulate`` of the scenario bit for bit. ``n`` vehicles step in one call on
the core's lanes, with the GIL released.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core, schema
from ._vehicles import Vehicles, control_period, rows, scalars, vehicle_scenarios
from ._vehicles import threads as _threads
from .controller import ROTORS, STATE_WIDTH, Command
from .errors import ConfigError, DivergenceError
from .scenario import Scenario, ScenarioLike

__all__ = ["ON_DIVERGENCE", "Plant"]

#: What :class:`Plant` does when a vehicle's state leaves the finite range
#: (docs/semantics.md §21): raise :class:`ftsc.DivergenceError`, or only mark it.
ON_DIVERGENCE = ("raise", "mark")

#: A step's duration must be a whole number of ``dt`` to this relative tolerance.
DURATION_TOLERANCE = 1e-9

#: Largest seed a scenario takes (docs/semantics.md §22).
_SEED_LIMIT = 2**53


def _rotor_coefficients(sc: Scenario, plant: bool) -> tuple[float, float, float]:
    """``kF``, ``kM`` and ``kF L`` of (6): the simulated vehicle's (the ``[plant]``
    overrides, else ``[vehicle]``'s, docs/semantics.md §17) or the model's."""
    overrides = sc["plant"] if plant else {}
    vehicle = sc["vehicle"]

    def value(key: str) -> float:
        return float(overrides.get(key, vehicle[key]))

    kf = value("kF")
    return kf, value("kM"), kf * value("L")


class Plant:
    """The vehicle side of a scenario for ``n`` vehicles, stepped by the caller.

    Parameters
    ----------
    scenario : str, path, dict, Scenario, or a list (any sequence) of them
        Anything :func:`ftsc.simulate` takes; its plant, actuators, disturbances,
        wind, random inputs, sensors, ``[initial]`` state and ``dt`` are used. A
        list gives one scenario per vehicle (the same structure, values may differ).
    n : int, optional
        Number of vehicles (default 1; for a list, its length).
    seed : int or sequence of int, optional
        Seeds of the random inputs and sensor noise, set as each vehicle's
        ``simulation.seed``: an int ``s`` gives vehicle ``i`` the seed ``s + i``; a
        sequence gives one per vehicle. By default vehicle ``i`` of one scenario
        gets that scenario's seed ``+ i``, and vehicles given as a list keep their
        own seeds.
    on_divergence : {"raise", "mark"}
        When a vehicle's state leaves the finite range (docs/semantics.md §21):
        raise :class:`ftsc.DivergenceError` after the step (default), or only mark
        it in :attr:`diverged`. Either way the vehicle stays where it left the
        range and the others go on.
    threads : int
        Threads the vehicles' blocks of eight are spread over in each step: 1 (the
        default, the caller's thread), 0 (all cores) or a count; the same bits
        whatever the count.

    Notes
    -----
    Arrays come per vehicle, without the vehicle axis (``state`` is ``(12,)``), for
    a plant made for a single vehicle (one scenario, ``n = 1``); with the leading
    axis ``n`` (``(n, 12)``) for a plant made with ``n > 1`` or a list of scenarios.
    A state is ``[x, y, z, φ, θ, ψ, ẋ, ẏ, ż, φ̇, θ̇, ψ̇]`` (world frame, z up; ZYX
    Euler angles and their rates), as :class:`ftsc.Controller` takes it.
    """

    def __init__(
        self,
        scenario: ScenarioLike | Vehicles,
        n: int | None = None,
        seed: int | Sequence[int] | None = None,
        *,
        on_divergence: str = "raise",
        threads: int = 1,
    ):
        if on_divergence not in ON_DIVERGENCE:
            raise ConfigError(
                f"on_divergence = {on_divergence!r}: must be one of {', '.join(map(repr, ON_DIVERGENCE))}"
            )
        listed = isinstance(scenario, (list, tuple))
        scs, batched = vehicle_scenarios(scenario, n)
        self._n = len(scs)
        self._batched = batched
        self._seeds = self._vehicle_seeds(scs, seed, listed)
        self._jsons = self._vehicle_jsons(scs, self._seeds)
        self._scenarios = scs
        self._threads = _threads(threads)
        self._core = _core.PlantStepper(self._jsons, self._threads)
        self._dt = float(self._core.dt)
        self._on_divergence = on_divergence
        self._diverged_at = np.full(self._n, np.nan)
        self._any_diverged = False
        # what the core reports of the current state, read once per state
        self._cache: dict[str, dict[str, np.ndarray]] = {}
        first = scs[0]
        self._period = control_period(first) or self._dt
        self._steps_of: dict[float, int] = {}
        self._default_steps = self._steps("duration", self._period)
        self._lags = float(first["actuators.time_constant"]) > 0.0
        # the rotors' map (6) with the plant's coefficients, per vehicle, and
        # whether the applied wrench is the commanded one (docs/semantics.md §4)
        distinct = {id(sc): sc for sc in scs}
        coefficients = {k: _rotor_coefficients(sc, plant=True) for k, sc in distinct.items()}
        kf, km, kl = (np.array([coefficients[id(sc)][j] for sc in scs]) for j in range(3))
        self._mixer = (kf, km, kl)
        self._passthrough = (
            not first["actuators.saturation"]
            and not self._lags
            and all(coefficients[k] == _rotor_coefficients(sc, plant=False) for k, sc in distinct.items())
        )

    @staticmethod
    def _vehicle_seeds(scs: list[Scenario], seed: Any, listed: bool) -> np.ndarray:
        n = len(scs)
        if seed is None:
            own = [int(sc["simulation.seed"]) for sc in scs]
            return np.array(own if listed else [own[0] + i for i in range(n)], dtype=np.int64)
        if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        elif isinstance(seed, (str, bytes)) or not isinstance(seed, Sequence | np.ndarray):
            raise ConfigError(f"seed = {seed!r}: must be an integer or a sequence of {n} integers")
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ConfigError(f"seed: {len(seeds)} seeds given for {n} vehicles")
            for i, s in enumerate(seeds):
                if isinstance(s, bool) or not isinstance(s, numbers.Integral):
                    raise ConfigError(f"seed[{i}] = {s!r}: must be an integer")
        for i, s in enumerate(seeds):
            if not 0 <= s < _SEED_LIMIT:
                raise ConfigError(f"seed of vehicle {i} = {s}: must be an integer in [0, 2^53)")
        return np.array(seeds, dtype=np.int64)

    @staticmethod
    def _vehicle_jsons(scs: list[Scenario], seeds: np.ndarray) -> list[str]:
        parsed: dict[int, dict[str, Any]] = {}
        out = []
        for sc, s in zip(scs, seeds.tolist()):
            if s == sc["simulation.seed"]:
                out.append(sc.to_json())
                continue
            data = parsed.setdefault(id(sc), json.loads(sc.to_json()))
            data["simulation"]["seed"] = s
            out.append(json.dumps(data))
        return out

    def _steps(self, name: str, duration: Any) -> int:
        """`duration` as a whole number of RK4 steps, or a ConfigError naming it."""
        if isinstance(duration, bool) or not isinstance(duration, numbers.Real):
            raise ConfigError(f"{name} = {duration!r}: must be a number (s)")
        d = float(duration)
        k = self._steps_of.get(d)
        if k is not None:
            return k
        if not (math.isfinite(d) and d > 0.0):
            raise ConfigError(f"{name} = {d}: must be a finite number > 0 (s)")
        k = round(d / self._dt)
        if k < 1 or abs(k * self._dt - d) > DURATION_TOLERANCE * d:
            raise ConfigError(
                f"{name} = {d}: must be a whole number of RK4 steps of dt = {self._dt} "
                f"(to {DURATION_TOLERANCE:g} relative); the nearest is {max(k, 1) * self._dt}"
            )
        if len(self._steps_of) < 64:
            self._steps_of[d] = k
        return k

    def _shaped(self, a: np.ndarray) -> Any:
        return a if self._batched else a[0]

    def _inputs(self) -> dict[str, np.ndarray]:
        """The core's :meth:`inputs` of the current state, read once per state (steps
        and resets clear it); never handed out, only copies of it."""
        got = self._cache.get("inputs")
        if got is None:
            got = self._cache["inputs"] = self._core.inputs()
        return got

    # --- what it is -----------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of vehicles."""
        return self._n

    @property
    def dt(self) -> float:
        """The RK4 step (s)."""
        return self._dt

    @property
    def t(self) -> float:
        """The plant's clock, ``k dt`` after ``k`` RK4 steps since the reset (s)."""
        return self._core.t

    @property
    def period(self) -> float:
        """What a step lasts by default: the scenario's control period if it has a
        ``simulation.control_rate``, else ``dt`` (s)."""
        return self._period

    @property
    def scenario(self) -> Scenario:
        """The scenario of vehicle 0 as given (its seed may differ, see :attr:`seeds`)."""
        return self._scenarios[0]

    @property
    def scenarios(self) -> list[Scenario]:
        """One scenario per vehicle, as given (without the seeds of :attr:`seeds`)."""
        return list(self._scenarios)

    def scenario_of(self, vehicle: int) -> Scenario:
        """Vehicle `vehicle`'s scenario, with the seed it runs with.

        Parameters
        ----------
        vehicle : int
            The vehicle's index, ``0 <= vehicle < n``.

        Returns
        -------
        Scenario
            ``ftsc.simulate`` of it flies this vehicle's plant (same seed, same inputs).
        """
        return Scenario(json.loads(self._jsons[vehicle]))

    @property
    def seeds(self) -> np.ndarray:
        """Each vehicle's ``simulation.seed``, ``(n,)``."""
        return self._seeds.copy()

    @property
    def rotors_lag(self) -> bool:
        """Whether the rotors lag (``actuators.time_constant > 0``)."""
        return self._lags

    @property
    def on_divergence(self) -> str:
        """What a step does when a vehicle diverges: ``"raise"`` or ``"mark"``."""
        return self._on_divergence

    @property
    def threads(self) -> int:
        """The threads each step runs on (1: the caller's; 0: all cores)."""
        return self._threads

    # --- state ----------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """The true state ``[x, y, z, φ, θ, ψ, ẋ, ẏ, ż, φ̇, θ̇, ψ̇]``, ``(12,)`` or
        ``(n, 12)``; for the rigid body the last three are the Euler-angle rates
        computed from the body rates."""
        return self._shaped(self._core.state())

    @property
    def measured(self) -> np.ndarray:
        """The state as the sensors report it (``[sensors]``: bias plus the noise of
        the current sample, one sample per :meth:`step`; docs/semantics.md §19)."""
        return self._shaped(self._core.measured())

    @property
    def raw_state(self) -> np.ndarray:
        """The plant's own state: for the rigid body ``[P, η, v, ω]`` with body rates
        ``ω = [p, q, r]`` (rad/s, body axes) in the last three; for model (4) the same
        as :attr:`state`."""
        return self._shaped(self._core.raw_state())

    @property
    def body_rates(self) -> np.ndarray:
        """``[p, q, r]`` (rad/s): the rigid body's body rates; model (4) treats the
        Euler-angle rates as body rates and returns those. ``(3,)`` or ``(n, 3)``."""
        return self._shaped(self._core.raw_state()[:, 9:12])

    def inputs(self) -> dict[str, Any]:
        """What acts on the vehicles now, at the end of the last step under the
        command it held: ``rotor_speed`` (rad/s), applied ``thrust`` (N) and
        ``torque`` (N·m), ``disturbance`` (the accelerations ``d``, 6) and ``wind``
        (m/s, world frame), each ``(w,)`` or ``(n, w)``.

        Right after a reset the rotors are at the reset's speeds with no commanded
        wrench: ``thrust`` and ``torque`` are (6) of those speeds with the plant's
        coefficients (``m g`` and zero at the default hover speeds), or zero where
        the rotors pass the commanded wrench through (saturation and lag off, the
        model's rotor coefficients); ``disturbance`` and ``wind`` are those at
        ``t = 0``, the generators' first samples, which the reset draws. With
        lagging rotors reset to the initial command's speeds, ``rotor_speed``,
        ``thrust``, ``torque`` and ``disturbance`` are ``ftsc.simulate``'s first
        recorded row (docs/loop.md, "The plant")."""
        return {k: self._shaped(v.copy()) for k, v in self._inputs().items()}

    @property
    def rotor_speed(self) -> np.ndarray:
        """The rotor speeds now (rad/s): the lagging rotors' states, otherwise the
        held command's speeds. What :meth:`ftsc.Controller.step` takes as
        `rotor_speed`."""
        return self._shaped(self._inputs()["rotor_speed"].copy())

    @property
    def thrust(self) -> Any:
        """The applied thrust under the held command (N), see :meth:`inputs`."""
        return self._shaped(self._inputs()["thrust"].copy())

    @property
    def torque(self) -> np.ndarray:
        """The applied torques under the held command (N·m), see :meth:`inputs`."""
        return self._shaped(self._inputs()["torque"].copy())

    @property
    def disturbance(self) -> np.ndarray:
        """The disturbance accelerations ``d`` acting now (6), see :meth:`inputs`."""
        return self._shaped(self._inputs()["disturbance"].copy())

    @property
    def wind(self) -> np.ndarray:
        """The wind velocity acting now (m/s, world frame), see :meth:`inputs`."""
        return self._shaped(self._inputs()["wind"].copy())

    @property
    def diverged(self) -> Any:
        """Per vehicle, whether its state left the finite range (bool, or ``(n,)``)."""
        return self._shaped(~np.isnan(self._diverged_at))

    @property
    def diverged_at(self) -> Any:
        """Per vehicle, the time its state left the finite range (NaN: it did not)."""
        return self._shaped(self._diverged_at.copy())

    def applied(self, command: Command) -> dict[str, Any]:
        """What `command` applies at the plant's current state, as ``simulate`` records
        it at a control instant (docs/semantics.md §4, §16). Nothing is stepped.

        Parameters
        ----------
        command : Command
            A command of :class:`ftsc.Controller` for this plant's vehicles.

        Returns
        -------
        dict
            ``thrust``, ``torque`` and ``rotor_speed`` of the rotors: lagging rotors at
            their current speeds, otherwise at the command's clamped speeds through (6)
            with the plant's coefficients (the command itself when the rotors pass it
            through). Per-vehicle arrays, or ``(n, …)`` for several vehicles.

        Raises
        ------
        ConfigError
            When `command` is not a :class:`ftsc.Command` for this plant's vehicles.
        """
        self._check_command(command)
        return {k: self._shaped(v.copy()) for k, v in self._applied(command.arrays()).items()}

    def _applied(self, raw: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """:meth:`applied` of a command's arrays, ``(n, …)``, not to be changed."""
        if self._lags:
            inputs = self._inputs()
            return {"thrust": inputs["thrust"], "torque": inputs["torque"], "rotor_speed": inputs["rotor_speed"]}
        if self._passthrough:
            return {"thrust": raw["thrust"], "torque": raw["torque"], "rotor_speed": raw["rotor_speed"]}
        # (6) as the core computes it: m[i][0] w0 + m[i][1] w1 + m[i][2] w2 + m[i][3] w3
        kf, km, kl = self._mixer
        w = raw["rotor_speed_squared"]
        w0, w1, w2, w3 = w[:, 0], w[:, 1], w[:, 2], w[:, 3]
        thrust = kf * w0 + kf * w1 + kf * w2 + kf * w3
        tx = 0.0 * w0 + kl * w1 + 0.0 * w2 + (-kl) * w3
        ty = (-kl) * w0 + 0.0 * w1 + kl * w2 + 0.0 * w3
        tz = km * w0 + (-km) * w1 + km * w2 + (-km) * w3
        return {"thrust": thrust, "torque": np.column_stack([tx, ty, tz]), "rotor_speed": raw["rotor_speed"]}

    # --- stepping -------------------------------------------------------------------
    def reset(self, state: Any = None, rotor_speed: Any = None) -> None:
        """Back to ``t = 0``: the generators and sensors at their first sample, no
        vehicle diverged.

        Parameters
        ----------
        state : array_like, optional
            ``(12,)`` or ``(n, 12)`` (Euler-angle rates; the rigid body converts them
            to body rates). Default: each scenario's ``[initial]``.
        rotor_speed : array_like, optional
            ``(4,)`` or ``(n, 4)``, rad/s >= 0: where lagging rotors start, and the
            speeds held until the first step. Default: each vehicle's hover speed
            ``sqrt(m g / (4 kF))`` (its ``[plant]`` mass and ``kF``). For
            ``simulate``'s start, pass the initial command's:
            ``Controller.reset(...).rotor_speed``.

        Raises
        ------
        ConfigError
            For arrays of the wrong shape, not finite, or negative rotor speeds;
            the plant is then unchanged.
        """
        s = None if state is None else rows("state", state, self._n, STATE_WIDTH)[0]
        w = None if rotor_speed is None else rows("rotor_speed", rotor_speed, self._n, ROTORS)[0]
        self._core.reset(s, w)
        self._cache.clear()
        self._diverged_at = np.full(self._n, np.nan)
        self._any_diverged = False

    def _check_command(self, command: Any) -> None:
        if not isinstance(command, Command):
            raise ConfigError(
                f"command = {command!r}: must be an ftsc.Command (or give rotor_speed=, or thrust= and torque=)"
            )
        if command.n != self._n:
            raise ConfigError(f"command: it is for {command.n} vehicle(s), the plant has {self._n}")

    def step(
        self,
        command: Command | None = None,
        duration: float | None = None,
        *,
        rotor_speed: Any = None,
        thrust: Any = None,
        torque: Any = None,
    ) -> None:
        """Holds a command for `duration` and integrates the vehicles over it.

        Give exactly one of:

        - `command`: a :class:`ftsc.Command` of :class:`ftsc.Controller`, held
          exactly (its thrust, torques and clamped ``ω_i²``): the bit-for-bit path;
        - `rotor_speed`: ``(4,)`` or ``(n, 4)`` rad/s >= 0, clamped to the rotors'
          limits when ``actuators.saturation`` is on;
        - `thrust` (N; a number or ``(n,)``) and `torque` (N·m; ``(3,)`` or
          ``(n, 3)``), turned into rotor speeds by (7) with the scenario's
          ``[vehicle]`` model and its limits, as ftsc's controller does.

        Parameters
        ----------
        duration : float, optional
            A whole number of ``dt`` (to 1e-9 relative); default :attr:`period`.

        Raises
        ------
        ConfigError
            For bad arguments, naming them; the plant is then unchanged.
        DivergenceError
            With ``on_divergence="raise"``, after the step, when a vehicle left the
            finite range during it: ``.t`` is the time of its first state out of
            range, ``.state`` its last state in range (where it stays),
            ``.vehicles`` the vehicles that diverged in this step. The plant stays
            usable.
        """
        steps = self._default_steps if duration is None else self._steps("duration", duration)
        given = [command is not None, rotor_speed is not None, thrust is not None or torque is not None]
        if sum(given) != 1:
            raise ConfigError(
                "step(): give exactly one of a command, rotor_speed=, or thrust= and torque= "
                f"(given: {', '.join(n for n, g in zip(('command', 'rotor_speed', 'thrust/torque'), given) if g) or 'none'})"
            )
        if command is not None:
            self._check_command(command)
            raw = command.arrays()
            self._core.step_exact(raw["thrust"], raw["torque"], raw["rotor_speed_squared"], steps)
        elif rotor_speed is not None:
            self._core.step_rotor_speeds(rows("rotor_speed", rotor_speed, self._n, ROTORS)[0], steps)
        else:
            if thrust is None or torque is None:
                raise ConfigError("step(): thrust= and torque= go together")
            f = scalars("thrust", thrust, self._n)[0]
            tq = rows("torque", torque, self._n, 3)[0]
            self._core.step_wrench(f, tq, steps)
        self._cache.clear()
        self._check_divergence()

    def _check_divergence(self) -> None:
        at = self._core.diverged()
        if self._n == 1 and math.isnan(at[0]):
            return
        new = ~np.isnan(at) & np.isnan(self._diverged_at)
        if not new.any():
            return
        self._diverged_at = at
        self._any_diverged = True
        if self._on_divergence == "mark":
            return
        vehicles = np.flatnonzero(new)
        first = int(vehicles[np.argmin(at[vehicles])])
        state = self._core.state()[first]
        who = (
            "the vehicle"
            if self._n == 1
            else f"vehicle {first}" + (f" (and {len(vehicles) - 1} more)" if len(vehicles) > 1 else "")
        )
        err = DivergenceError(
            f"{who} diverged at t = {at[first]:g} s: its state left the finite range "
            f"(non-finite or |x| > {schema.DIVERGENCE_LIMIT:g}, docs/semantics.md §21)",
            t=float(at[first]),
            state=state,
        )
        err.vehicles = vehicles.tolist()
        raise err

    def __repr__(self) -> str:
        model = self._scenarios[0]["plant.model"]
        return f"<Plant {self._scenarios[0].name!r} ({model}): {self._n} vehicle(s), t = {self.t:g} s>"
