"""ftsc.gym's speed (docs/gym.md, "Speed"): environment steps per second of
``QuadrotorVectorEnv`` for N = 1, 1,000 and 10,000 sub-environments in each action
mode, on the ``hover`` task — ftsc's rigid body with drag and rotor inertia,
lagging saturated rotors, a 5 m/s wind with moderate Dryden turbulence — with
control at 100 Hz and the plant's RK4 at 1 kHz (one environment step is ten RK4
steps), on all cores (``threads=0``); and one environment step per environment
against one RK4 step of ``simulate("hover-wind")`` (metrics only), timed
alternately in one process.

    pip install '.[bench,gym]' && python -m pytest benches/test_bench_gym.py -s

The plain script runs the big N with a breakdown (the core's plant and controller
calls alone, alternated with the environment's steps, and the Python rest) and a
random policy's reset cost:

    python benches/test_bench_gym.py --n 10000 --steps 200 --threads 0
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np
import pytest

pytest.importorskip("gymnasium")

import ftsc
import ftsc.gym as fg
from ftsc import _core

MODES = ("rotor_speed", "wrench", "residual")
SIZES = (1, 1000, 10_000)


def make(n: int, mode: str, threads: int = 0, seed: int = 0) -> fg.QuadrotorVectorEnv:
    envs = fg.QuadrotorVectorEnv(n, "hover", action=mode, threads=threads)
    envs.reset(seed=seed)
    return envs


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("n", SIZES)
def test_vector_env_step(benchmark, n, mode):
    benchmark.group = f"QuadrotorVectorEnv.step, hover task, 100 Hz / RK4 1 kHz, threads=0, action {mode}"
    envs = make(n, mode)
    zero = np.zeros(envs.action_space.shape, dtype=np.float32)
    for _ in range(3):
        envs.step(zero)
    obs, *_ = benchmark(envs.step, zero)
    assert obs.shape == (n, 19)
    median = benchmark.stats.stats.median
    benchmark.extra_info["ms_per_step"] = median * 1e3
    benchmark.extra_info["env_steps_per_s"] = n / median
    benchmark.extra_info["us_per_env_step"] = median * 1e6 / n


@pytest.mark.parametrize("mode", MODES)
def test_single_env_step(benchmark, mode):
    benchmark.group = "QuadrotorEnv.step (one environment)"
    env = fg.QuadrotorEnv("hover", action=mode)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)

    def step():
        out = env.step(zero)
        if out[2] or out[3]:
            env.reset()
        return out

    benchmark(step)
    benchmark.extra_info["env_steps_per_s"] = 1 / benchmark.stats.stats.median


def simulate_per_rk4_step() -> float:
    """Seconds per RK4 step of ``simulate("hover-wind")``, metrics only (30 s, 30,000 steps)."""
    sc = ftsc.Scenario.builtin("hover-wind")
    steps = round(sc["simulation.duration"] / sc["simulation.dt"])
    t0 = time.perf_counter()
    _core.simulate(sc.to_json(), False)
    return (time.perf_counter() - t0) / steps


def paired(n: int, mode: str, rounds: int = 7, steps: int = 20, threads: int = 0) -> dict[str, float]:
    """Environment step per environment against one ``simulate()`` RK4 step,
    alternating (the order swapped every round); medians over the rounds."""
    envs = make(n, mode, threads)
    zero = np.zeros(envs.action_space.shape, dtype=np.float32)
    for _ in range(3):
        envs.step(zero)
    simulate_per_rk4_step()
    env_t, sim_t = [], []
    for r in range(rounds):
        for job in ("env", "sim") if r % 2 == 0 else ("sim", "env"):
            if job == "env":
                t0 = time.perf_counter()
                for _ in range(steps):
                    envs.step(zero)
                env_t.append((time.perf_counter() - t0) / steps / n)
            else:
                sim_t.append(simulate_per_rk4_step())
    ratios = [e / s for e, s in zip(env_t, sim_t)]
    return {
        "env_us": statistics.median(env_t) * 1e6,
        "sim_us": statistics.median(sim_t) * 1e6,
        "ratio": statistics.median(ratios),
    }


@pytest.mark.parametrize("mode", MODES)
def test_env_step_against_simulate(benchmark, mode):
    benchmark.group = "one env step per environment (N = 10,000) against one RK4 step of simulate('hover-wind')"
    out: dict[str, float] = {}

    def run() -> None:
        out.update(paired(10_000, mode, rounds=5, steps=10))

    benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(out)
    print(
        f"\n{mode}: one env step per environment {out['env_us']:.2f} µs, one simulate() RK4 step "
        f"{out['sim_us']:.3f} µs: {out['ratio']:.1f}× (an env step integrates 10 RK4 steps: "
        f"{out['ratio'] / 10:.2f}× their cost)"
    )


# --- the plain script ---------------------------------------------------------------
class _CoreAlone:
    """The core's calls an environment step makes, on steppers of their own (the
    plant; the controller too in residual mode), and the reads after them."""

    def __init__(self, envs: fg.QuadrotorVectorEnv):
        lanes = envs.lanes
        self.cfg = cfg = lanes.config
        n = lanes.n
        base = cfg.scenario.to_json()
        self.plant = _core.PlantStepper([base] * n, lanes.threads, True)
        self.ctrl = _core.ControllerStepper([base] * n, lanes.threads, True) if cfg.action == "residual" else None
        self.w = np.full((n, 4), cfg.hover_speed)
        self.x = self.plant.state()
        if self.ctrl is not None:
            self.ctrl.reset(0.0, self.x)
        self.t = np.zeros(n)
        self.k = 0

    def step(self) -> tuple[float, float]:
        t0 = time.perf_counter()
        if self.ctrl is not None:
            c = self.ctrl.step_each(self.t, self.x, None, self.w, np.zeros((len(self.t), 3)))
            self.plant.step_exact(c["thrust"], c["torque"], c["rotor_speed_squared"], self.cfg.substeps)
        else:
            self.plant.step_rotor_speeds(self.w, self.cfg.substeps)
        t1 = time.perf_counter()
        # what the environment reads after its step (ftsc.gym._lanes.Lanes.read)
        self.x = self.plant.state()
        self.w = self.plant.rotor_speed()
        self.plant.diverged()
        self.plant.times()
        t2 = time.perf_counter()
        self.k += 1
        self.t = np.full(len(self.t), self.k * self.cfg.substeps * self.cfg.dt)
        return t1 - t0, t2 - t1


def _interleaved(envs: fg.QuadrotorVectorEnv, steps: int) -> tuple[float, float, float]:
    """Medians of an environment step (zero action) and of the core's calls alone,
    one after the other step by step, so both see the machine in the same state."""
    core = _CoreAlone(envs)
    zero = np.zeros(envs.action_space.shape, dtype=np.float32)
    env_t, core_t, read_t = [], [], []
    for k in range(steps):
        for job in ("env", "core") if k % 2 == 0 else ("core", "env"):
            if job == "env":
                t0 = time.perf_counter()
                envs.step(zero)
                env_t.append(time.perf_counter() - t0)
            else:
                c, r = core.step()
                core_t.append(c)
                read_t.append(r)
    return statistics.median(env_t), statistics.median(core_t), statistics.median(read_t)


def _random_steps(envs: fg.QuadrotorVectorEnv, steps: int, seed: int = 0) -> tuple[float, float]:
    """Median step under uniform random actions, and the episodes ended per step."""
    envs.action_space.seed(seed)
    times, ended = [], 0
    for _ in range(steps):
        a = envs.action_space.sample()
        t0 = time.perf_counter()
        _, _, term, trunc, _ = envs.step(a)
        times.append(time.perf_counter() - t0)
        ended += int(term.sum() + trunc.sum())
    return statistics.median(times), ended / steps


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=10_000)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--modes", nargs="+", default=list(MODES))
    args = p.parse_args()
    n = args.n
    print(f"N = {n}, threads = {args.threads}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    print(f"simulate('hover-wind') metrics only: {simulate_per_rk4_step() * 1e6:.3f} µs per RK4 step")
    for mode in args.modes:
        t0 = time.perf_counter()
        envs = make(n, mode, args.threads)
        build = time.perf_counter() - t0
        for _ in range(3):
            envs.step(np.zeros(envs.action_space.shape, dtype=np.float32))
        env, core, read = _interleaved(envs, args.steps)
        rand, ended = _random_steps(envs, max(20, args.steps // 2))
        print(
            f"{mode:12s} zero action: {env * 1e3:7.2f} ms/step = {n / env:10,.0f} env steps/s "
            f"(core step {core * 1e3:.2f} ms + reads {read * 1e3:.2f} ms + Python {(env - core - read) * 1e3:.2f} ms); "
            f"random actions: {rand * 1e3:7.2f} ms/step = {n / rand:10,.0f} env steps/s, "
            f"{ended:.1f} episodes ended per step; build + first reset {build:.1f} s"
        )
    out = {m: paired(n, m, rounds=5, steps=max(5, args.steps // 10), threads=args.threads) for m in args.modes}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
