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
def _core_alone(envs: fg.QuadrotorVectorEnv, steps: int) -> tuple[float, float]:
    """Seconds per step of the core's calls an environment step makes, on steppers of
    their own (the plant; the controller in residual mode), and the reads."""
    lanes = envs.lanes
    cfg = lanes.config
    n = lanes.n
    base = cfg.scenario.to_json()
    plant = _core.PlantStepper([base] * n, lanes.threads, True)
    ctrl = _core.ControllerStepper([base] * n, lanes.threads, True) if cfg.action == "residual" else None
    w = np.full((n, 4), cfg.hover_speed)
    x = plant.state()
    if ctrl is not None:
        ctrl.reset(0.0, x)
    t = np.zeros(n)
    step_t, read_t = [], []
    for k in range(steps):
        t0 = time.perf_counter()
        if ctrl is not None:
            t = t + cfg.period if k else t
            c = ctrl.step_each(t, x, None, w, np.zeros((n, 3)))
            plant.step_exact(c["thrust"], c["torque"], c["rotor_speed_squared"], cfg.substeps)
        else:
            plant.step_rotor_speeds(w, cfg.substeps)
        t1 = time.perf_counter()
        x = plant.state()
        w = plant.inputs()["rotor_speed"]
        plant.diverged()
        t2 = time.perf_counter()
        step_t.append(t1 - t0)
        read_t.append(t2 - t1)
    return statistics.median(step_t), statistics.median(read_t)


def _env_steps(envs: fg.QuadrotorVectorEnv, actions: np.ndarray | None, steps: int) -> tuple[float, int]:
    zero = np.zeros(envs.action_space.shape, dtype=np.float32)
    times, ended = [], 0
    for k in range(steps):
        a = zero if actions is None else actions[k % len(actions)]
        t0 = time.perf_counter()
        _, _, term, trunc, _ = envs.step(a)
        times.append(time.perf_counter() - t0)
        ended += int(term.sum() + trunc.sum())
    return statistics.median(times), ended


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=10_000)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--modes", nargs="+", default=list(MODES))
    p.add_argument("--rounds", type=int, default=3, help="alternating rounds of env / core alone")
    args = p.parse_args()
    n = args.n
    print(f"N = {n}, threads = {args.threads}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    print(f"simulate('hover-wind') metrics only: {simulate_per_rk4_step() * 1e6:.3f} µs per RK4 step")
    for mode in args.modes:
        t0 = time.perf_counter()
        envs = make(n, mode, args.threads)
        build = time.perf_counter() - t0
        env_ms, core_ms, read_ms = [], [], []
        for _ in range(args.rounds):
            env_ms.append(_env_steps(envs, None, args.steps)[0])
            c, r = _core_alone(envs, max(10, args.steps // 4))
            core_ms.append(c)
            read_ms.append(r)
        env, core, read = (statistics.median(v) for v in (env_ms, core_ms, read_ms))
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (50, *envs.action_space.shape)).astype(np.float32)
        rand, ended = _env_steps(envs, actions, max(20, args.steps // 2))
        print(
            f"{mode:12s} zero action: {env * 1e3:7.2f} ms/step = {n / env:10,.0f} env steps/s "
            f"(core step {core * 1e3:.2f} ms + reads {read * 1e3:.2f} ms + Python {max(env - core - read, 0) * 1e3:.2f} ms); "
            f"random actions: {rand * 1e3:7.2f} ms/step = {n / rand:10,.0f} env steps/s, "
            f"{ended / max(20, args.steps // 2):.1f} episodes ended per step; build + first reset {build:.1f} s"
        )
    out = {m: paired(n, m, rounds=5, steps=max(5, args.steps // 10), threads=args.threads) for m in args.modes}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
