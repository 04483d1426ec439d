"""The random numbers of docs/semantics.md §22, written out from the page in pure
Python (64-bit integers as Python ints, masked), against what the core draws: a
batch's sampled values and run seeds, and a run's sensor noise. So the page holds
enough to reproduce a stochastic scenario or a batch."""

from __future__ import annotations

import math

import numpy as np

import ftsc

MASK = (1 << 64) - 1
G = 0x9E3779B97F4A7C15


def mix(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def bits(seed: int, run: int, stream: int, k: int) -> int:
    key = mix(
        mix(mix((seed + G) & MASK) ^ ((run * G + 0x632BE59BD9B4E019) & MASK))
        ^ ((stream * 0xD1B54A32D192ED03 + 0x8CB92BA72F3D8DD7) & MASK)
    )
    return mix(key ^ ((k * 0xAEF17502108EF2D9 + G) & MASK))


def u(seed: int, run: int, stream: int, k: int) -> float:
    return (bits(seed, run, stream, k) >> 11) * 2.0**-53


def pair(seed: int, run: int, stream: int, j: int) -> tuple[float, float]:
    u1 = ((bits(seed, run, stream, 2 * j) >> 11) + 1) * 2.0**-53
    r = math.sqrt(-2.0 * math.log(u1))
    angle = 2.0 * math.pi * u(seed, run, stream, 2 * j + 1)
    return r * math.cos(angle), r * math.sin(angle)


def test_a_batch_draws_its_values_and_seeds_as_the_page_says():
    seed = 7
    vary = {
        "plant.m": "uniform(0.5, 1.0)",  # variation 0
        "plant.Ix": "normal(0.01, 0.001)",  # 1
        "controller.position.p": ftsc.choice([7, 9, 11]),  # 2
    }
    mc = ftsc.monte_carlo("case1", 0, seed=seed, vary=vary)
    for i in (0, 1, 2, 3, 41, 2**40 + 5):
        sc = mc.scenario_of(i)
        assert sc["plant.m"] == 0.5 + (1.0 - 0.5) * u(seed, i, 0, 0)
        # the Monte Carlo normal: attempt 0, u1 = 1 − u(0), u2 = u(1), the cosine half
        z = math.sqrt(-2.0 * math.log(1.0 - u(seed, i, 1, 0))) * math.cos(2.0 * math.pi * u(seed, i, 1, 1))
        assert math.isclose(sc["plant.Ix"], 0.01 + 0.001 * z, rel_tol=1e-14), i
        assert sc["controller.position.p"] == [7, 9, 11][min(math.floor(u(seed, i, 2, 0) * 3), 2)]
        assert sc["simulation.seed"] == bits(seed, i, MASK, 0) >> 11


def test_sensor_noise_takes_the_pairs_of_stream_1000():
    # components 2p, 2p + 1 of update j take pair 6j + p (cosine, sine); one
    # update per plant step of a sampled loop
    sd = np.arange(1, 13) * 0.1
    run_seed = 12345
    sc = ftsc.Scenario.builtin("case1").replace(
        {
            "sensors.noise.position": sd[0:3].tolist(),
            "sensors.noise.attitude": sd[3:6].tolist(),
            "sensors.noise.velocity": sd[6:9].tolist(),
            "sensors.noise.attitude_rate": sd[9:12].tolist(),
            "simulation.seed": run_seed,
            "simulation.control_rate": 100.0,
        }
    )
    plant = ftsc.Plant(sc)
    plant.reset()
    for j in range(4):
        noise = (plant.measured - plant.state) / sd
        expected = [pair(run_seed, 0, 1000, 6 * j + c // 2)[c % 2] for c in range(12)]
        np.testing.assert_allclose(noise, expected, rtol=0, atol=1e-13, err_msg=f"update {j}")
        plant.step(rotor_speed=np.full(4, 600.0))
