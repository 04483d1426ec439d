"""A lock on the results: the exact bits of a set of runs, as hashes.

Not a correctness test (the reference comparisons, analytic solutions and
convergence orders are those); this one fails whenever any result changes in its
last bit, which a refactor, a speed change or a new feature must not do. An issue
that asks for a model change updates the hashes in the same commit and says so
(CONTRIBUTING.md). Results are the same bits on every machine and vector path
(docs/semantics.md; the core uses only IEEE operations and its own libm).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import ftsc


def _hash(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()[:16]


def _metrics(r: ftsc.SimResult) -> np.ndarray:
    return np.concatenate([r.metrics[m] for m in ftsc.schema.METRICS])


#: name → (scenario, overrides), (hash of the recording, hash of the metrics)
LOCKED = {
    "case1": (("case1", {}), ("cbb5663afe5cc254", "135a4b7f2ffee131")),
    "case1-tsmc": (("case1-tsmc", {}), ("3977c82fba99798c", "22fd5721dc25582c")),
    "case1-pid": (("case1-pid", {}), ("97c8f92f909077cd", "212aacb506058e92")),
    "case2": (("case2", {}), ("53d99d8bfe7d66df", "474637d881dd73df")),
    "case2-do": (("case2-do", {}), ("577226e733ea0985", "1142fd39f772cfef")),
    "helix": (("helix", {}), ("dc2562d44cace618", "6b8547591b6bcac3")),
    "hover-wind": (("hover-wind", {}), ("4f020ab8af61c002", "4c343c3b6cb16adc")),
    "figure8-mismatch": (("figure8-mismatch", {}), ("cf111828d0f90ef7", "860f53e9ad184fd4")),
    "sampled-rigid": (
        (
            "case2-do",
            {
                "plant.model": "rigid-body",
                "simulation.control_rate": 500.0,
                "actuators.time_constant": 0.02,
                "actuators.saturation": True,
                "sensors.noise.velocity": [0.01, 0.01, 0.01],
                "simulation.duration": 3.0,
            },
        ),
        ("f839a7bff5822b83", "745b3a595b00115d"),
    ),
    "step": (
        (
            "case1",
            {"reference": {"kind": "step", "position": [1, 2, 3], "yaw": 0.3, "t0": 0.5}, "simulation.duration": 4.0},
        ),
        ("f0ca552d8d21cdca", "6c8799dd940e1360"),
    ),
    "waypoints": (
        ("case1", {"reference": {"kind": "waypoints"}, "simulation.duration": 7.0}),
        ("53c9ea99e3a68788", "c36a6b2b6046e30b"),
    ),
    "lissajous": (
        ("case1-pid", {"reference": {"kind": "lissajous"}, "simulation.duration": 4.0, "plant.model": "rigid-body"}),
        ("181bd423f3786a6f", "4efbea1b4fb9352a"),
    ),
}


@pytest.mark.parametrize("name", list(LOCKED))
def test_runs_keep_their_bits(name):
    (scenario, overrides), (data, metrics) = LOCKED[name]
    r = ftsc.simulate(scenario, overrides)
    assert (_hash(r.data), _hash(_metrics(r))) == (data, metrics)


def test_a_monte_carlo_batch_keeps_its_bits():
    vary = {
        "plant.m": ftsc.relative(0.2),
        "controller.position.alpha": "uniform(1, 2)",
        "disturbance.1.frequency": "uniform(2,6)",
    }
    mc = ftsc.monte_carlo("case2-do", n=40, seed=3, vary=vary, progress=False)
    table = np.column_stack([mc[c] for c in mc.table if c not in ("status", "message")])
    assert _hash(table) == "089b5c44dd885300"
