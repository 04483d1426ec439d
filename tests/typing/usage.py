"""Calls as the docs show them, for mypy (``[tool.mypy] files``; CI's mypy step):
the package's annotations must accept what a user writes. Not run by pytest."""

from __future__ import annotations

import numpy as np

import ftsc
import ftsc.gym

base = ftsc.Scenario.builtin("case2-do")
res = ftsc.simulate("case2-do", {"observer.position.enabled": True}, simulation__duration=1.0)
res2 = ftsc.simulate(base.replace({"controller.position.alpha": 2.0}))
table = ftsc.compare([res, res2])
windowed = res.compute_metrics(t_from=0.5)

# one scenario per vehicle, in a variable (list[Scenario], list[str]) or a tuple
scs = [base.replace({"plant.m": 0.6 + 0.01 * i}) for i in range(3)]
names = ["helix", "helix"]
plant, ctrl = ftsc.Plant(scs), ftsc.Controller(scs)
ftsc.Plant(names)
ftsc.Controller(("helix", base))
rec = ftsc.Recorder(plant)
cmd = ctrl.reset(plant.state)
plant.reset(rotor_speed=cmd.rotor_speed)
cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
rec.record(plant, cmd)
plant.step(cmd)
plant.step(rotor_speed=np.full((3, 4), 600.0), duration=0.01)

mc = ftsc.monte_carlo(
    "case2-do",
    8,
    seed=1,
    vary={"plant.m": ftsc.relative(0.2), "controller.position.alpha": "uniform(1, 2)"},
    threads=None,
    progress=False,
)
again = ftsc.simulate(mc.scenario_of(3))
summary = mc.summary()
bounds = ftsc.theory.settling_time_bound(ftsc.simulate("case1"))

env = ftsc.gym.QuadrotorEnv("hover", vary={"plant.m": "relative(0.2)"})
try:
    ftsc.simulate("case1", simulation__dt=10.0)
except ftsc.DivergenceError as e:
    rows_before = e.result.position
except ftsc.ConfigError as e:
    print(e)
