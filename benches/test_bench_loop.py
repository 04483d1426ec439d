"""The loop opened (docs/loop.md): the cost of one ``ftsc.Controller.step`` and
one ``ftsc.Plant.step`` (a control period of 10 RK4 steps: 100 Hz at dt = 1 ms,
1 kHz at dt = 0.1 ms) for 1, 1,000 and 10,000 vehicles, on the rigid body with
drag, lagging saturated rotors, both observers and a 5 m/s wind with moderate
Dryden turbulence (``hover-wind``), on one thread and for 10,000 on two; and a Python loop of both at 100 Hz against
``simulate()`` of the same run in sampled mode, timed alternately in one process.

    pip install '.[bench]' && python -m pytest benches/test_bench_loop.py -s

Each test stores its per-call and per-vehicle times in ``extra_info``; the last
prints the paired loop / simulate ratios.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pytest

import ftsc

#: (vehicles, threads)
SIZES = [(1, 1), (1000, 1), (10_000, 1), (10_000, 2)]
RATES = {"100 Hz": (100.0, 1e-3), "1 kHz": (1000.0, 1e-4)}


def scenario(rate: float = 100.0, dt: float = 1e-3, duration: float = 10.0) -> ftsc.Scenario:
    return ftsc.Scenario.builtin("hover-wind").replace(
        {"simulation.control_rate": rate, "simulation.dt": dt, "simulation.duration": duration}
    )


def _per_vehicle(benchmark, n: int) -> None:
    median = benchmark.stats.stats.median
    benchmark.extra_info["us_per_call"] = median * 1e6
    benchmark.extra_info["us_per_vehicle"] = median * 1e6 / n


@pytest.mark.parametrize(("n", "threads"), SIZES)
def test_controller_step(benchmark, n, threads):
    benchmark.group = "Controller.step, hover-wind at 100 Hz (both observers, saturation, lag)"
    sc = scenario()
    plant = ftsc.Plant(sc, n=n)
    state = plant.state
    ctrl = ftsc.Controller(sc, n=n, threads=threads)
    ctrl.reset(state)
    clock = {"k": 0}
    period = ctrl.period

    def step():
        clock["k"] += 1
        return ctrl.step(clock["k"] * period, state)

    cmd = benchmark(step)
    assert cmd.n == n and np.isfinite(cmd.arrays()["rotor_speed"]).all()
    _per_vehicle(benchmark, n)


@pytest.mark.parametrize("rate", list(RATES))
@pytest.mark.parametrize(("n", "threads"), SIZES)
def test_plant_step(benchmark, n, threads, rate):
    benchmark.group = f"Plant.step, one control period = 10 RK4 steps at {rate}, rigid body + lag + Dryden"
    sc = scenario(*RATES[rate])
    plant = ftsc.Plant(sc, n=n, on_divergence="mark", threads=threads)
    cmd = ftsc.Controller(sc, n=n).reset(plant.state)
    assert round(plant.period / plant.dt) == 10
    benchmark(plant.step, cmd)
    assert plant.t > 0
    _per_vehicle(benchmark, n)


def _python_loop(sc: ftsc.Scenario) -> np.ndarray:
    """The loop of docs/loop.md over the whole scenario; returns the last state."""
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    for _ in range(round(sc["simulation.duration"] / plant.period)):
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        plant.step(cmd)
    return plant.state


def _recorded_loop(sc: ftsc.Scenario) -> ftsc.SimResult:
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    rec = ftsc.Recorder(plant)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    for _ in range(round(sc["simulation.duration"] / plant.period) + 1):
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        rec.record(plant, cmd)
        plant.step(cmd)
    return rec.result()


def test_python_loop_against_simulate(benchmark):
    benchmark.group = "hover-wind 10 s at 100 Hz: Python loop of Controller and Plant against simulate()"
    sc = scenario()
    took: dict[str, list[float]] = {"loop": [], "recorded loop": [], "simulate": []}
    out: dict[str, object] = {}
    jobs = {
        "loop": lambda: _python_loop(sc),
        "recorded loop": lambda: _recorded_loop(sc),
        "simulate": lambda: ftsc.simulate(sc),
    }

    def round_() -> None:
        order = list(jobs)
        if len(took["loop"]) % 2:
            order.reverse()
        for name in order:
            t0 = time.perf_counter()
            out[name] = jobs[name]()
            took[name].append(time.perf_counter() - t0)

    benchmark.pedantic(round_, rounds=9, iterations=1, warmup_rounds=1)
    # the same run: the loop ends on simulate's last state, bit for bit
    res = out["simulate"]
    last = np.concatenate([res.position[-1], res.attitude[-1], res.velocity[-1], res.attitude_rate[-1]])
    np.testing.assert_array_equal(out["loop"], last)
    medians = {k: statistics.median(v) for k, v in took.items()}
    ratios = [a / b for a, b in zip(took["loop"], took["simulate"])]
    benchmark.extra_info.update({f"{k}_ms": v * 1e3 for k, v in medians.items()})
    benchmark.extra_info["loop_over_simulate_median"] = statistics.median(ratios)
    print(
        "\nhover-wind, 10 s, 100 Hz control, dt = 1 ms, medians of 9 alternating rounds: "
        + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in medians.items())
        + f"; loop / simulate {statistics.median(ratios):.2f}x (each {', '.join(f'{r:.2f}' for r in ratios)})"
    )
