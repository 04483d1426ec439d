"""The environments' engine: ``n`` quadrotors on the core's independent plant
lanes (``_core.PlantStepper(..., independent=True)``, one lane and one clock per
sub-environment), with the controller's lanes for the residual action mode, and
everything per step in whole-array numpy — actions to commands, observations,
rewards, terminations. No Python loop runs over the environments in a step;
one runs over the environments that start an episode (each gets its scenario
from the Monte Carlo sampler and its lanes are reset).

Gymnasium is not imported here: :mod:`ftsc.gym.env` wraps this engine in
``gymnasium.Env`` and ``gymnasium.vector.VectorEnv``. The semantics (spaces,
reward, termination, randomisation, determinism) are documented in docs/gym.md.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ftsc import _core
from ftsc._vehicles import real_array
from ftsc.distributions import vary_spec
from ftsc.errors import ConfigError, did_you_mean, quote
from ftsc.gym._reference import References
from ftsc.scenario import Scenario, ScenarioLike, as_scenario

__all__ = [
    "ACTIONS",
    "OBSERVATION",
    "OBSERVATION_SIZE",
    "REWARD_WEIGHTS",
    "TASKS",
    "Config",
    "Lanes",
    "Task",
]

#: Action modes: the width of the action and what it commands.
ACTIONS: dict[str, int] = {"rotor_speed": 4, "wrench": 4, "residual": 3}

#: The observation, in order: (name, width, unit). docs/gym.md documents each.
OBSERVATION: tuple[tuple[str, int, str], ...] = (
    ("position_error", 3, "m"),
    ("attitude", 3, "rad"),
    ("velocity_error", 3, "m/s"),
    ("attitude_rate", 3, "rad/s"),
    ("reference_acceleration", 3, "m/s²"),
    ("rotor_speed", 4, "1"),
)
OBSERVATION_SIZE = sum(w for _, w, _ in OBSERVATION)

# scenario fields a run's length and recording come from: an environment's
# episodes take theirs from its own arguments, so varying these changes nothing
_EPISODE_FIELDS = ("simulation.duration", "simulation.record_every")

#: The reward's terms and their default weights (docs/gym.md): the reward is
#: ``alive − min(position ‖e_p‖² + attitude (φ² + θ² + e_ψ²) + velocity ‖e_v‖² +
#: rate ‖η̇ − [0, 0, ψ̇_d]‖² + action ‖a‖², COST_CAP)`` per step.
REWARD_WEIGHTS: dict[str, float] = {
    "alive": 1.0,
    "position": 1.0,
    "velocity": 0.1,
    "attitude": 0.1,
    "rate": 0.01,
    "action": 0.01,
}

#: The most a step's cost takes off the reward (a diverged step costs this).
COST_CAP = 100.0

#: The largest seed: seeds of sub-environments are ``seed + i``, each < 2^64.
SEED_LIMIT = 2**64


@dataclass(frozen=True)
class Task:
    """A built-in task: a built-in scenario with changes, the default
    randomisation and the default episode length."""

    name: str
    scenario: str
    overrides: Mapping[str, Any]
    vary: Mapping[str, str]
    time_limit: float
    description: str


_WIND = {
    "wind.mean": [5.0, 0.0, 0.0],
    "wind.turbulence.intensity": "moderate",
    "wind.turbulence.altitude": 10.0,
    "plant.drag_quadratic": 0.01,
}

#: The built-in tasks (docs/gym.md): both fly ftsc's rigid body with lagging,
#: saturating rotors in a 5 m/s wind with moderate Dryden turbulence.
TASKS: dict[str, Task] = {
    "hover": Task(
        "hover",
        "hover-wind",
        {},
        {
            "initial.position.0": "uniform(-0.5, 0.5)",
            "initial.position.1": "uniform(-0.5, 0.5)",
            "initial.position.2": "uniform(1.5, 2.5)",
        },
        10.0,
        "hold [0, 0, 2] m, yaw 0, from a random start within ±0.5 m, in 5 m/s wind with moderate Dryden turbulence",
    ),
    "track": Task(
        "track",
        "helix",
        {**_WIND, "actuators.omega_max": 1500.0},
        {
            "initial.position.0": "uniform(1.7, 2.3)",
            "initial.position.1": "uniform(-0.3, 0.3)",
            "initial.position.2": "uniform(0.7, 1.3)",
        },
        20.0,
        "follow the helix (r = 2 m, 0.5 rad/s, climb 0.2 m/s, tangent heading) from a random start within ±0.3 m "
        "of its first point, in 5 m/s wind with moderate Dryden turbulence",
    ),
}


def _number(name: str, value: Any, low: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise ConfigError(f"{name} = {quote(value)}: must be a finite number")
    x = float(value)
    if low is not None and (x <= low if strict else x < low):
        raise ConfigError(f"{name} = {quote(value)}: must be {'>' if strict else '>='} {low:g}")
    return x


def _vector(name: str, value: Any, width: int, low: float | None = None, strict: bool = False) -> np.ndarray:
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        value = [value] * width
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {quote(value)}: must be a number or {width} numbers") from None
    if a.shape != (width,):
        raise ConfigError(f"{name} = {quote(value)}: must be a number or {width} numbers")
    for k, x in enumerate(a.tolist()):
        _number(f"{name}[{k}]", x, low, strict)
    return a


@dataclass
class Config:
    """Everything an environment is made of, resolved and checked (the
    arguments of :class:`ftsc.gym.QuadrotorEnv`)."""

    scenario: Scenario
    action: str
    vary: list[dict[str, Any]]
    vary_json: str
    period: float
    dt: float
    substeps: int
    max_steps: int
    weights: dict[str, float]
    box: np.ndarray
    ground: float
    attitude_limit: float
    residual_scale: np.ndarray
    obs_clip: float
    task: str | None
    # the action maps, from the controller's model ([vehicle]) and the rotors' limits
    hover_speed: float = 0.0
    rotor_half_range: float = 0.0
    hover_thrust: float = 0.0
    torque_scale: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotors_lag: bool = False
    sensors: bool = False
    omega_bounds: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def build(
        cls,
        task: str = "hover",
        *,
        action: str = "rotor_speed",
        scenario: ScenarioLike | None = None,
        overrides: Mapping[str, Any] | None = None,
        vary: Mapping[str, Any] | None = None,
        control_rate: float = 100.0,
        time_limit: float | None = None,
        max_episode_steps: int | None = None,
        reward_weights: Mapping[str, float] | None = None,
        box: Any = 2.0,
        ground: float = 0.0,
        attitude_limit: float = 1.2,
        residual_scale: Any = 1.0,
        obs_clip: float = 100.0,
    ) -> Config:
        if action not in ACTIONS:
            raise ConfigError(
                f"action = {quote(action)}: must be one of {', '.join(map(repr, ACTIONS))}{did_you_mean(action, ACTIONS)}"
            )
        if not isinstance(task, str) or task not in TASKS:
            raise ConfigError(
                f"task = {quote(task)}: must be one of {', '.join(map(repr, TASKS))}{did_you_mean(task, TASKS)}"
            )
        spec: Task | None = None
        if scenario is None:
            spec = TASKS[task]
            sc = as_scenario(spec.scenario).replace(dict(spec.overrides))
        else:
            sc = as_scenario(scenario)
        rate = _number("control_rate", control_rate, 0.0, strict=True)
        sc = sc.replace({**dict(overrides or {}), "simulation.control_rate": rate})
        if vary is None:
            vary = dict(spec.vary) if spec is not None else sc.montecarlo.get("vary", {})
        vspec = vary_spec(sc, vary)
        for path in (d["path"] for d in vspec):
            if path in _EPISODE_FIELDS:
                raise ConfigError(
                    f"vary[{path!r}]: has no effect on an episode, whose length is the environment's "
                    "(time_limit= or max_episode_steps=) and which records nothing"
                )
        dt = float(sc["simulation.dt"])
        substeps = round(1.0 / (rate * dt))
        period = substeps * dt
        if time_limit is not None and max_episode_steps is not None:
            raise ConfigError("time_limit and max_episode_steps: give one of them")
        if max_episode_steps is not None:
            if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, numbers.Integral):
                raise ConfigError(f"max_episode_steps = {quote(max_episode_steps)}: must be an integer >= 1")
            max_steps = int(max_episode_steps)
            if max_steps < 1:
                raise ConfigError(f"max_episode_steps = {max_steps}: must be an integer >= 1")
        else:
            limit = spec.time_limit if (time_limit is None and spec is not None) else time_limit
            if limit is None:
                limit = float(sc["simulation.duration"])
            limit = _number("time_limit", limit, 0.0, strict=True)
            max_steps = max(1, math.floor(limit / period + 1e-9))
        weights = dict(REWARD_WEIGHTS)
        if reward_weights is not None:
            if not isinstance(reward_weights, Mapping):
                raise ConfigError(f"reward_weights = {quote(reward_weights)}: must be a mapping of term → weight")
            for k, v in reward_weights.items():
                if k not in weights:
                    raise ConfigError(
                        f"reward_weights: unknown term {quote(k)} (the terms: {', '.join(REWARD_WEIGHTS)})"
                    )
                weights[k] = _number(f"reward_weights[{k!r}]", v)
        cfg = cls(
            scenario=sc,
            action=action,
            vary=vspec,
            vary_json=json.dumps(vspec),
            period=period,
            dt=dt,
            substeps=substeps,
            max_steps=max_steps,
            weights=weights,
            box=_vector("box", box, 3, 0.0, strict=True),
            ground=_number("ground", ground),
            attitude_limit=_number("attitude_limit", attitude_limit, 0.0, strict=True),
            residual_scale=_vector("residual_scale", residual_scale, 3, 0.0, strict=True),
            obs_clip=_number("obs_clip", obs_clip, 0.0, strict=True),
            task=spec.name if spec is not None else None,
        )
        cfg._maps()
        References([sc["reference"]])  # the kind is one the environments can sample
        return cfg

    def _maps(self) -> None:
        sc = self.scenario
        v = sc["vehicle"]
        a = sc["actuators"]
        m, g, kf, km, arm = (float(v[k]) for k in ("m", "g", "kF", "kM", "L"))
        w_min, w_max = float(a["omega_min"]), float(a["omega_max"])
        hover = math.sqrt(m * g / (4.0 * kf))
        half = min(w_max - hover, hover - w_min)
        if self.action == "rotor_speed" and not half > 0.0:
            raise ConfigError(
                f"actuators: the hover speed sqrt(m g / (4 kF)) = {hover:.6g} rad/s of [vehicle] must lie inside "
                f"[omega_min, omega_max] = [{w_min:g}, {w_max:g}] for the rotor-speed actions"
            )
        self.hover_speed = hover
        self.rotor_half_range = half if half > 0.0 else hover
        self.hover_thrust = m * g
        self.torque_scale = np.array([kf * arm * hover * hover, kf * arm * hover * hover, km * hover * hover])
        self.rotors_lag = float(a["time_constant"]) > 0.0
        self.omega_bounds = (w_min, w_max)
        paths = [d["path"] for d in self.vary]
        noisy = any(any(x != 0.0 for x in vec) for tab in sc["sensors"].values() for vec in tab.values())
        self.sensors = noisy or any(p.startswith("sensors.") for p in paths)

    @property
    def vary_paths(self) -> list[str]:
        return [d["path"] for d in self.vary]


class Lanes:
    """`n` sub-environments of one :class:`Config` on the core's lanes.

    The state after the last step or start is read once (:meth:`read`) and the
    observation, reward and termination computed from it in numpy.
    """

    def __init__(self, config: Config, n: int, threads: int = 1):
        self.config = config
        self.n = n
        self.threads = threads
        base = config.scenario.to_json()
        self._base = base
        self.plant = _core.PlantStepper([base] * n, threads, True)
        self.controller = _core.ControllerStepper([base] * n, threads, True) if config.action == "residual" else None
        self.steps = np.zeros(n, dtype=np.int64)
        self.episode = np.zeros(n, dtype=np.int64)
        self.seed = np.zeros(n, dtype=np.uint64)
        self.values = np.full((n, len(config.vary)), np.nan)
        self.jsons: list[str] = [base] * n
        self.reference = References([config.scenario["reference"]] * n)
        # the sampled scenarios are read back only when the reference is drawn
        self._reference_varies = any(p.split(".")[0] == "reference" for p in config.vary_paths)
        self.started = np.zeros(n, dtype=bool)  # per sub-environment: an episode has begun
        # what read() fills
        self.state = np.zeros((n, 12))
        self.measured = self.state
        self.rotor_speed = np.zeros((n, 4))
        self.diverged = np.zeros(n, dtype=bool)
        self.t = np.zeros(n)
        self._ref: tuple[np.ndarray, ...] = ()
        self._bad = np.zeros(n, dtype=bool)  # non-finite commands or measurements this step
        self._m = config.substeps
        w = config.weights
        # the error terms in the state's order, then the action's
        self._w = [w[k] for k in ("position", "attitude", "velocity", "rate", "action")]
        self._alive = w["alive"]
        self._limits = np.array([*config.box, config.attitude_limit, config.attitude_limit])
        self._errors = np.zeros((n, 12))
        self._measured_errors = self._errors
        if config.vary:
            # a randomisation that switches a part of the vehicle on or off fails
            # here, at construction, rather than at the first reset
            values, js = self.sample(0, 0)
            try:
                _core.PlantStepper([base, js], 1, True)
            except ConfigError:
                raise self._structure_error(0, 0, values) from None

    # --- episodes ---------------------------------------------------------------------
    def sample(self, seed: int, episode: int) -> tuple[list[float], str]:
        """Episode `episode`'s scenario of seed `seed`: run `episode` of the Monte
        Carlo batch of seed `seed` over the config's ``vary`` (docs/semantics.md §22)."""
        values, js, message = _core.monte_carlo_sample(self._base, self.config.vary_json, int(seed), int(episode))
        if js is None:
            raise ConfigError(
                f"vary: episode {episode} of seed {seed} draws an invalid scenario ({message}); "
                "narrow the distributions"
            )
        return values, js

    def _structure_error(self, seed: int, episode: int, values: Sequence[float]) -> ConfigError:
        """The error for a drawn scenario whose structure differs from the base's:
        the sub-environments' lanes are built once, from the base (a zero noise,
        bias, disturbance or wind term is no term at all, docs/gym.md). Names the
        ``vary`` path whose value alone makes the difference, if one does."""
        sc = self.config.scenario
        where = f"episode {episode} of seed {seed}"
        for d, v in zip(self.config.vary, values):
            path = d["path"]
            try:
                _core.PlantStepper([self._base, sc.replace({path: v}).to_json()], 1, True)
                continue
            except ConfigError:
                pass
            try:
                has = float(sc[path])
            except (KeyError, TypeError, ValueError):
                has = None
            if has == 0.0:
                rule = (
                    "switches on a part of the vehicle that the scenario has off (0), but every "
                    "episode keeps the scenario's structure: give the scenario a non-zero value there too"
                )
            elif v == 0.0:
                rule = (
                    "switches off (0) a part of the vehicle that the scenario has on, but every "
                    "episode keeps the scenario's structure: draw values that are never 0"
                )
            else:
                rule = "changes the vehicle's structure, but every episode keeps the scenario's structure"
            return ConfigError(f"vary[{path!r}] = {quote(v)} (drawn in {where}): {rule}")
        return ConfigError(
            f"vary: {where} draws a scenario whose structure (the parts of the vehicle switched on, "
            "a zero noise, bias, disturbance or wind term being off) differs from the scenario's; "
            "every episode keeps the scenario's structure"
        )

    def start(self, lanes: np.ndarray, seeds: np.ndarray, episodes: np.ndarray) -> None:
        """Starts episode ``episodes[j]`` of seed ``seeds[j]`` on sub-environment
        ``lanes[j]``: its scenario drawn, plant (and controller) reset at t = 0."""
        lanes = np.asarray(lanes, dtype=np.int64)
        if len(lanes) == 0:
            return
        for s in seeds.tolist():
            if not 0 <= int(s) < SEED_LIMIT:
                raise ConfigError(f"seed = {s}: must be an integer in [0, 2^64)")
        drawn = [self.sample(s, e) for s, e in zip(seeds.tolist(), episodes.tolist())]
        jsons = [js for _, js in drawn]
        idx = lanes.tolist()
        try:
            self._reset_lanes(lanes, idx, jsons)
        except ConfigError:
            for (values, js), s, e in zip(drawn, seeds.tolist(), episodes.tolist()):
                try:
                    _core.PlantStepper([self._base, js], 1, True)
                except ConfigError:
                    raise self._structure_error(s, e, values) from None
            raise
        if self._reference_varies:
            self.reference.set(lanes, [json.loads(js)["reference"] for js in jsons])
        self.steps[lanes] = 0
        self._bad[lanes] = False
        self.seed[lanes] = seeds.astype(np.uint64)
        self.episode[lanes] = episodes
        if self.values.shape[1]:
            self.values[lanes] = np.array([v for v, _ in drawn], dtype=np.float64).reshape(len(idx), -1)
        for j, i in enumerate(idx):
            self.jsons[i] = jsons[j]
        self.started[lanes] = True

    def _reset_lanes(self, lanes: np.ndarray, idx: list[int], jsons: list[str]) -> None:
        """Resets the plant's (and controller's) lanes `idx` to the scenarios `jsons`."""
        if self.controller is None:
            # lagging rotors start at the model's hover speed, what the zero action
            # commands (the plant's own would tell the agent the drawn mass)
            self.plant.reset_vehicles(idx, jsons, None, np.full((len(idx), 4), self.config.hover_speed))
        else:
            self.plant.reset_vehicles(idx, jsons)
            # the contract of docs/loop.md: the controller starts on the plant's
            # true initial state, lagging rotors at its initial command
            x0 = np.ascontiguousarray(self.plant.state()[lanes])
            init = self.controller.reset_vehicles(idx, 0.0, x0, jsons)
            if self.config.rotors_lag:
                self.plant.reset_vehicles(idx, None, None, np.ascontiguousarray(init["rotor_speed"]))

    def scenario_of(self, i: int) -> Scenario:
        """Sub-environment `i`'s scenario of its current episode (its seed included)."""
        return Scenario(json.loads(self.jsons[i]))

    # --- stepping ---------------------------------------------------------------------
    def times(self) -> np.ndarray:
        """Each sub-environment's episode time ``k dt`` (the plant's clock, k = m·steps)."""
        return (self.steps * self._m).astype(np.float64) * self.config.dt

    def act(self, actions: np.ndarray, idle: np.ndarray | None = None) -> None:
        """One environment step of every sub-environment under `actions` (n, width),
        in [−1, 1]; `idle` lanes (about to start an episode) get the zero action."""
        cfg = self.config
        a = actions
        if idle is not None:
            a = a.copy()
            a[idle] = 0.0
        bad = self._bad
        bad[:] = False
        m = self._m
        if cfg.action == "rotor_speed":
            w = cfg.hover_speed + cfg.rotor_half_range * a
            self.plant.step_rotor_speeds(w, m)
        elif cfg.action == "wrench":
            thrust = cfg.hover_thrust * (1.0 + a[:, 0])
            torque = np.ascontiguousarray(a[:, 1:4] * cfg.torque_scale)
            self.plant.step_wrench(thrust, torque, m)
        else:
            assert self.controller is not None
            x = self.measured
            if not np.isfinite(x).all():  # (the plant keeps its states finite: a guard)
                finite = np.asarray(np.isfinite(x).all(axis=1))
                x = np.where(finite[:, None], x, 0.0)
                bad |= ~finite
            offset = np.ascontiguousarray(a * cfg.residual_scale)
            measured_w = self.rotor_speed if cfg.rotors_lag else None
            cmd = self.controller.step_each(self.times(), x, None, measured_w, offset)
            thrust, torque, w2 = cmd["thrust"], cmd["torque"], cmd["rotor_speed_squared"]
            if not cmd["finite"]:  # the core's test of every thrust, torque and ω²
                ok = np.asarray(np.isfinite(thrust) & np.isfinite(torque).all(axis=1) & np.isfinite(w2).all(axis=1))
                # a command out of the finite range: hover instead, and the episode ends
                bad |= ~ok
                thrust = np.where(ok, thrust, cfg.hover_thrust)
                torque = np.where(ok[:, None], torque, 0.0)
                w2 = np.where(ok[:, None], w2, cfg.hover_speed**2)
            self.plant.step_exact(thrust, torque, w2, m)
        self.steps += 1

    def read(self) -> None:
        """Reads the state of every sub-environment and the references at their
        times, and forms the tracking errors the observation and reward share."""
        p = self.plant
        self.state = p.state()
        self.measured = p.measured() if self.config.sensors else self.state
        self.rotor_speed = p.rotor_speed()
        self.diverged = ~np.isnan(p.diverged())
        self.t = self.times()
        self._ref = self.reference.state(self.t)
        self._errors = self._tracking(self.state)
        self._measured_errors = self._tracking(self.measured) if self.config.sensors else self._errors

    def reference_now(self) -> dict[str, np.ndarray]:
        """The references at each sub-environment's time now (copies)."""
        pos, vel, acc, yaw, rate = self.reference.sample(self.t)
        return {"position": pos.copy(), "velocity": vel.copy(), "acceleration": acc.copy(), "yaw": yaw.copy(),
                "yaw_rate": rate.copy()}  # fmt: skip

    def _tracking(self, x: np.ndarray) -> np.ndarray:
        """The errors of states `x` against the reference state, in the state's order
        (n, 12): ``[P − P_d, φ, θ, wrap(ψ − ψ_d), Ṗ − Ṗ_d, φ̇, θ̇, ψ̇ − ψ̇_d]``."""
        e = x - self._ref[0]
        e[:, 5] = _wrap(e[:, 5])
        return e

    # --- what the agent gets ------------------------------------------------------------
    def observation(self) -> np.ndarray:
        """(n, 19) float32: docs/gym.md, "Observation"."""
        cfg = self.config
        obs = np.empty((self.n, OBSERVATION_SIZE), dtype=np.float32)
        obs[:, 0:12] = self._measured_errors
        obs[:, 12:15] = self._ref[1]
        obs[:, 15:19] = (self.rotor_speed - cfg.hover_speed) * (1.0 / cfg.rotor_half_range)
        clip = np.float32(cfg.obs_clip)
        np.minimum(obs, clip, out=obs)
        np.maximum(obs, -clip, out=obs)
        return obs

    def outcome(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Reward (n,) and the causes of termination (n,) each: crashed (below the
        ground, or roll or pitch beyond the limit), out of the box around the
        reference, diverged (the plant's divergence, or a non-finite measurement
        or command); and truncated (the time limit, not terminated)."""
        if self.n == 1 and self.scalar_outcome:
            return self._outcome_one(actions)
        cfg = self.config
        e = self._errors
        # element-wise, in a fixed order: a matrix product's summation order may
        # change with n, and a sub-environment's bits must not
        sq = e * e
        cost = self._w[0] * (sq[:, 0] + sq[:, 1] + sq[:, 2])
        for k in range(1, 4):
            cost += self._w[k] * (sq[:, 3 * k] + sq[:, 3 * k + 1] + sq[:, 3 * k + 2])
        a2 = actions * actions
        u = a2[:, 0].copy()
        for k in range(1, a2.shape[1]):
            u += a2[:, k]
        cost += self._w[4] * u
        diverged = self.diverged | self._bad
        cost = np.fmin(cost, COST_CAP)  # (fmin: a NaN cost is the cap too)
        if diverged.any():
            cost[diverged] = COST_CAP
        reward = self._alive - cost
        # |e| of x, y, z, φ, θ against the box and the attitude limit, in one comparison
        # (the reference's roll and pitch are 0: e holds φ and θ themselves)
        beyond = np.abs(e[:, 0:5]) > self._limits
        out = beyond[:, 0] | beyond[:, 1] | beyond[:, 2]
        crashed = (self.state[:, 2] < cfg.ground) | beyond[:, 3] | beyond[:, 4]
        truncated = (self.steps >= cfg.max_steps) & ~(crashed | out | diverged)
        return reward, crashed, out, diverged, truncated

    #: One sub-environment's outcome in Python floats (numpy's per-call cost is most
    #: of a small array's): the same operations in the same order, the same bits.
    scalar_outcome = True

    def _outcome_one(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        cfg = self.config
        e = self._errors[0].tolist()
        w = self._w
        sq = [v * v for v in e]
        cost = w[0] * (sq[0] + sq[1] + sq[2])
        for k in range(1, 4):
            cost += w[k] * (sq[3 * k] + sq[3 * k + 1] + sq[3 * k + 2])
        a2 = [v * v for v in actions[0].tolist()]
        u = a2[0]
        for v in a2[1:]:
            u += v
        cost += w[4] * u
        diverged = bool(self.diverged[0] or self._bad[0])
        if diverged or not cost < COST_CAP:
            cost = COST_CAP
        lim = self._limits.tolist()
        out = abs(e[0]) > lim[0] or abs(e[1]) > lim[1] or abs(e[2]) > lim[2]
        crashed = float(self.state[0, 2]) < cfg.ground or abs(e[3]) > lim[3] or abs(e[4]) > lim[4]
        truncated = int(self.steps[0]) >= cfg.max_steps and not (crashed or out or diverged)
        return (
            np.array([self._alive - cost]),
            np.array([crashed]),
            np.array([out]),
            np.array([diverged]),
            np.array([truncated]),
        )


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles to [−π, π)."""
    return np.remainder(a + math.pi, 2.0 * math.pi) - math.pi


def check_actions(name: str, actions: Any, n: int, width: int, batched: bool) -> np.ndarray:
    """`actions` as (n, width) float64 in [−1, 1] (clipped); non-finite values or
    a wrong shape raise a ConfigError naming `name`."""
    a = real_array(name, actions)
    want = (n, width) if batched else (width,)
    if a.shape != want:
        raise ConfigError(f"{name}: an array of shape {a.shape}; the action space has shape {want}")
    if not np.isfinite(a).all():
        raise ConfigError(f"{name}: must be finite (got {quote(a.tolist())})")
    a = np.minimum(a.reshape(n, width), 1.0)
    return np.maximum(a, -1.0, out=a)


def seeds_for(name: str, seed: Any, n: int) -> np.ndarray | None:
    """A reset's seed as one per sub-environment: an int `s` gives ``s + i``, a
    sequence one each (None: keep the seeds); None if `seed` is None."""
    if seed is None:
        return None
    if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
        s = int(seed)
        if not 0 <= s <= SEED_LIMIT - n:
            raise ConfigError(f"{name} = {s}: must be an integer in [0, 2^64 − {n}]")
        return np.array([s + i for i in range(n)], dtype=np.uint64)
    if isinstance(seed, Sequence) and not isinstance(seed, (str, bytes)):
        if len(seed) != n:
            raise ConfigError(f"{name}: {len(seed)} seeds for {n} environments")
        out = []
        for i, s in enumerate(seed):
            if isinstance(s, bool) or not isinstance(s, numbers.Integral) or not 0 <= int(s) < SEED_LIMIT:
                raise ConfigError(f"{name}[{i}] = {quote(s)}: must be an integer in [0, 2^64)")
            out.append(int(s))
        return np.array(out, dtype=np.uint64)
    raise ConfigError(f"{name} = {quote(seed)}: must be an integer, a sequence of integers or None")
