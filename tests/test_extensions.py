"""The issue #5 extensions from the Python side: the built-in scenarios hover-wind,
helix and figure8-mismatch fly and track; `ftsc run` writes their figures (with
the path figure for trajectory references); stochastic runs are pure functions of
their seed, also inside Monte Carlo batches; a sensor bias moves the true
position by minus the bias; a waypoint reference passes through its points; bad
input is rejected with messages that say what is wrong."""

from __future__ import annotations

import contextlib
import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

import ftsc
from ftsc import cli, plot
from ftsc.metrics import METRICS

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def builtin_runs() -> dict[str, ftsc.SimResult]:
    return {name: ftsc.simulate(name) for name in ("hover-wind", "helix", "figure8-mismatch")}


def _max_error_after(r: ftsc.SimResult, t0: float) -> float:
    late = r.t >= t0
    return float(np.max(np.abs(r.position[late] - r.position_ref[late])))


# --- the built-in scenarios -------------------------------------------------------------------
# Measured at the time of writing (max |x − x_d| over the three axes, t >= 5 s):
# hover-wind 0.0116 m, helix 1.4e-4 m, figure8-mismatch 3.5e-3 m. The bounds leave
# a margin of about 3x and are still far below the size of the manoeuvres (2 m).
BOUNDS = {"hover-wind": 0.03, "helix": 1e-3, "figure8-mismatch": 0.01}


@pytest.mark.parametrize("name", list(BOUNDS))
def test_builtin_scenario_flies_and_tracks(builtin_runs, name):
    r = builtin_runs[name]
    sc = ftsc.Scenario.builtin(name)
    assert r.success and r.message == "ok"
    assert r.scenario["plant.model"] == "rigid-body"
    assert len(r) == round(sc["simulation.duration"] / sc["simulation.dt"]) + 1
    assert np.all(np.isfinite(r.data))
    assert _max_error_after(r, 5.0) < BOUNDS[name]
    # rotor speeds stay inside the actuator limits when saturation is on
    if sc["actuators.saturation"]:
        assert r.rotor_speed.min() >= sc["actuators.omega_min"] - 1e-9
        assert r.rotor_speed.max() <= sc["actuators.omega_max"] + 1e-9


def test_references_are_the_documented_shapes(builtin_runs):
    """The recorded references against the formulas of docs/references.md."""
    h = builtin_runs["helix"]
    th = 0.5 * h.t
    want = np.column_stack([2.0 * np.cos(th), 2.0 * np.sin(th), 1.0 + 0.2 * h.t])
    np.testing.assert_allclose(h.position_ref, want, rtol=0, atol=1e-12)
    # tangent heading: ψ_d = θ + π/2, and ψ follows it (unwrapped: 10 rad in 20 s)
    late = h.t >= 5.0
    assert np.max(np.abs(h.attitude[late, 2] - (th[late] + np.pi / 2))) < 0.01
    hw = builtin_runs["hover-wind"]
    np.testing.assert_array_equal(hw.position_ref, np.tile([0.0, 0.0, 2.0], (len(hw), 1)))
    f8 = builtin_runs["figure8-mismatch"]
    assert np.ptp(f8.position_ref[:, 2]) == 0.0 and f8.position_ref[0, 2] == 2.0
    # a figure eight: x spans twice the size (2 m) and y half of x
    np.testing.assert_allclose(np.ptp(f8.position_ref[:, :2], axis=0), [4.0, 2.0], atol=1e-3)


def test_wind_needs_the_drag_to_matter(builtin_runs):
    """In 5 m/s wind along +x the drag pushes the vehicle along +x: the position
    observer must estimate at least the mean wind's drag, and the thrust must lean
    against it (its x component is cφ sθ cψ + sφ sψ ≈ sin θ at ψ = 0, so θ < 0);
    without wind neither happens."""
    r = builtin_runs["hover-wind"]
    calm = ftsc.simulate("hover-wind", overrides={"wind.mean": [0.0, 0.0, 0.0], "wind.turbulence.intensity": "none"})
    late = r.t >= 5.0
    # drag of the mean wind alone: (0.10·5 + 0.01·25) N / 0.625 kg = 1.2 m/s² along +x
    assert np.mean(r.disturbance_estimate[late, 0]) > 1.2 * 0.9
    assert np.max(np.abs(calm.disturbance_estimate[late, 0])) < 0.05
    assert np.mean(r.attitude[late, 1]) < -0.1
    assert np.max(np.abs(calm.attitude[late, :2])) < 0.01


# --- plots ---------------------------------------------------------------------------------------
def test_path_figure_draws_flown_and_reference_paths(builtin_runs):
    r = builtin_runs["helix"]
    fig = plot.path(r)
    top, d3 = fig.axes
    assert d3.name == "3d" and top.name != "3d"
    assert (top.get_xlabel(), top.get_ylabel()) == ("$x$ [m]", "$y$ [m]")
    assert d3.get_zlabel() == "$z$ [m]"
    flown = [ln for ln in top.get_lines() if ln.get_label() == "FTSC + DO"]
    ref = [ln for ln in top.get_lines() if ln.get_label() == "reference"]
    assert len(flown) == 1 and len(ref) == 1
    np.testing.assert_array_equal(flown[0].get_xdata(), r.position[:, 0])
    np.testing.assert_array_equal(ref[0].get_ydata(), r.position_ref[:, 1])
    legend = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert {"start", "reference", "reference start", "reference end"} <= set(legend)
    assert any(t.startswith("end, t = 20") for t in legend)
    assert fig._suptitle.get_text().endswith("helix")
    # into a given axes
    fig2, ax = plt.subplots()
    assert plot.path(r, ax=ax) is fig2 and ax.get_title().endswith("helix")
    with pytest.raises(ValueError, match="3-D"):
        plot.path(r, ax=ax, view="3d")


def test_overview_of_a_rigid_body_run(builtin_runs):
    r = builtin_runs["helix"]
    fig = r.plot()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "rotor speed [rad/s]" in labels and "tilt from vertical [deg]" in labels
    # ψ turns through 10 rad: it gets its own axis, so φ and θ stay readable
    assert r"$\psi$ [rad] (right axis)" in labels
    (rotor_ax,) = [ax for ax in fig.axes if ax.get_ylabel() == "rotor speed [rad/s]"]
    lo, hi = rotor_ax.get_ylim()
    assert lo < 100.0 and hi > 1300.0  # the saturation limits are in view
    # the paper plant keeps its four panels
    assert len(ftsc.simulate("case1", simulation__duration=1.0).plot().axes) == 4


# --- the command line -----------------------------------------------------------------------------
def test_ftsc_run_hover_wind_writes_its_figures(tmp_path):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = cli.main(["run", "hover-wind", "--out", str(tmp_path), "--plot", "--set", "simulation.duration=3"])
    assert status == 0
    out = buf.getvalue()
    assert out.startswith("hover-wind") and "3001 samples" in out
    for kind in (
        "overview",
        "position",
        "attitude",
        "position_control",
        "attitude_control",
        "trajectory",
        "disturbance",
    ):
        f = tmp_path / f"hover-wind-{kind}.png"
        assert f.is_file() and f.read_bytes()[:8] == PNG_MAGIC, kind
        assert str(f) in out
    # a set-point: no path figure; the rigid body is outside the theory: no convergence figure
    assert not (tmp_path / "hover-wind-path.png").exists()
    assert not (tmp_path / "hover-wind-convergence.png").exists()
    assert (tmp_path / "hover-wind.npz").is_file()


def test_ftsc_run_of_a_trajectory_adds_the_path_figure(tmp_path):
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.main(["run", "helix", "--out", str(tmp_path), "--plot", "--set", "simulation.duration=2"]) == 0
    assert (tmp_path / "helix-path.png").read_bytes()[:8] == PNG_MAGIC


# --- determinism ------------------------------------------------------------------------------------
def test_stochastic_run_is_a_function_of_its_seed():
    short = {"simulation.duration": 5.0}
    a = ftsc.simulate("hover-wind", overrides=short)
    b = ftsc.simulate("hover-wind", overrides=short)
    assert np.array_equal(a.data, b.data)
    c = ftsc.simulate("hover-wind", overrides={**short, "simulation.seed": 2})
    assert np.array_equal(a.t, c.t)
    # another turbulence realisation: a visibly different flight, not round-off
    assert np.max(np.abs(a.attitude[:, :2] - c.attitude[:, :2])) > 1e-2
    # without turbulence nothing is random: the seed changes no bit
    calm = {**short, "wind.turbulence.intensity": "none"}
    d = ftsc.simulate("hover-wind", overrides=calm)
    e = ftsc.simulate("hover-wind", overrides={**calm, "simulation.seed": 2})
    assert np.array_equal(d.data, e.data)


def _assert_reproduces(mc: ftsc.MonteCarloResult, runs) -> None:
    for i in runs:
        r = ftsc.simulate(mc.scenario_of(i))
        for m in METRICS:
            np.testing.assert_array_equal(mc.metric(m)[i], r.metrics[m], err_msg=f"run {i}, {m}")


def _same_table(a: ftsc.MonteCarloResult, b: ftsc.MonteCarloResult) -> None:
    assert a.table.keys() == b.table.keys()
    for k in a.table:
        np.testing.assert_array_equal(a.table[k], b.table[k], err_msg=k)


def test_monte_carlo_of_figure8_mismatch():
    sc = ftsc.Scenario.builtin("figure8-mismatch").replace({"simulation.duration": 4.0})
    one = ftsc.monte_carlo(sc, n=16, threads=1, progress=False)
    assert len(one) == 16 and np.all(one["status"] == "ok")
    # the file's table: plant mass within ±20 % of the controller's 0.625 kg
    m = one["plant.m"]
    assert np.all((m >= 0.5) & (m <= 0.75)) and np.ptp(m) > 0.1
    _assert_reproduces(one, range(16))
    _same_table(one, ftsc.monte_carlo(sc, n=16, threads=2, progress=False))
    # the runs differ (mass mismatch changes the tracking)
    assert np.unique(one["IAE.x"]).size == 16


def test_monte_carlo_of_a_stochastic_scenario():
    sc = ftsc.Scenario.builtin("hover-wind").replace({"simulation.duration": 3.0})
    vary = {"wind.mean.0": "uniform(3, 7)"}
    one = ftsc.monte_carlo(sc, n=16, seed=3, vary=vary, threads=1, progress=False)
    assert np.all(one["status"] == "ok")
    w = one["wind.mean.0"]
    assert np.all((w >= 3.0) & (w < 7.0))
    _assert_reproduces(one, range(16))
    _same_table(one, ftsc.monte_carlo(sc, n=16, seed=3, vary=vary, threads=2, progress=False))
    # every run has its own turbulence seed, and it matters: the same run with
    # another run's seed flies differently
    seeds = [one.scenario_of(i)["simulation.seed"] for i in range(16)]
    assert len(set(seeds)) == 16
    s0 = one.scenario_of(0)
    r0 = ftsc.simulate(s0)
    swapped = ftsc.simulate(s0.replace({"simulation.seed": seeds[1]}))
    assert np.max(np.abs(r0.attitude - swapped.attitude)) > 1e-3
    # and another batch seed draws other runs
    other = ftsc.monte_carlo(sc, n=16, seed=4, vary=vary, threads=1, progress=False)
    assert not np.array_equal(other["wind.mean.0"], w)


# --- sensors ---------------------------------------------------------------------------------------
def test_position_bias_offsets_the_true_position_by_minus_the_bias():
    b = 0.05
    r = ftsc.simulate("case1", overrides={"sensors.bias.position": [b, 0.0, 0.0]})
    late = r.t >= 8.0
    e = r.position[late] - r.position_ref[late]
    # the controller drives the measured x + b to x_d, so the true x settles at x_d − b
    np.testing.assert_allclose(e[:, 0], -b, atol=1e-3)
    # the other axes, without bias, settle on the reference
    assert np.max(np.abs(e[:, 1:])) < 1e-3


# --- waypoints -------------------------------------------------------------------------------------
WAYPOINTS = """
name = "wp"
[simulation]
duration = 8.0
[initial]
position = [0.0, 0.0, 1.0]
[reference]
kind = "waypoints"
order = "min-jerk"
points = [
  [0.0, 0.0, 1.0, 0.0],
  [1.5, 0.0, 1.5, 0.0],
  [1.5, 1.0, 2.0, 0.3],
  [0.0, 1.0, 2.0, 0.3],
]
times = [0.0, 2.0, 4.5, 7.0]
"""


def test_waypoints_reference_passes_through_its_points():
    sc = ftsc.Scenario.from_toml_string(WAYPOINTS)
    assert sc["reference.kind"] == "waypoints"
    r = ftsc.simulate(sc)
    assert r.success
    points = np.array([[0.0, 0.0, 1.0], [1.5, 0.0, 1.5], [1.5, 1.0, 2.0], [0.0, 1.0, 2.0]])
    for ti, p in zip([0.0, 2.0, 4.5, 7.0], points):
        k = int(np.argmin(np.abs(r.t - ti)))
        assert abs(r.t[k] - ti) < 1e-9
        np.testing.assert_allclose(r.position_ref[k], p, rtol=0, atol=1e-9)
    # after the last time the last point is held
    np.testing.assert_allclose(
        r.position_ref[r.t >= 7.0], np.tile(points[-1], (int(np.sum(r.t >= 7.0)), 1)), atol=1e-12
    )
    # in between it moves (not a step): halfway through segment 1 it lies between the points
    k = int(np.argmin(np.abs(r.t - 1.0)))
    assert 0.0 < r.position_ref[k, 0] < 1.5
    # and the vehicle follows it
    assert np.max(np.abs(r.position[-1] - points[-1])) < 0.05


# --- bad input -------------------------------------------------------------------------------------
def test_unknown_turbulence_key_gets_a_suggestion():
    with pytest.raises(ftsc.ConfigError, match=r"wind\.turbulence\.intensty.*did you mean 'intensity'"):
        ftsc.Scenario.builtin("hover-wind").replace({"wind.turbulence.intensty": "light"})
    text = '[plant]\nmodel = "rigid-body"\ndrag_linear = [0.1, 0.1, 0.1]\n[wind.turbulence]\naltitdue = 10.0\n'
    with pytest.raises(ftsc.ConfigError, match="did you mean 'altitude'"):
        ftsc.Scenario.from_toml_string(text)


def test_control_rate_not_a_whole_number_of_steps_is_rejected():
    with pytest.raises(ftsc.ConfigError, match=r"simulation\.control_rate = 300") as exc:
        ftsc.simulate("case1", overrides={"simulation.control_rate": 300, "simulation.dt": 1e-3})
    assert "simulation.dt" in str(exc.value)
    # 250 Hz is 4 steps: accepted
    assert ftsc.simulate("case1", overrides={"simulation.control_rate": 250, "simulation.duration": 0.5}).success


def test_wind_on_the_paper_plant_is_rejected():
    with pytest.raises(ftsc.ConfigError, match=r'wind.*needs plant\.model = "rigid-body".*drag') as exc:
        ftsc.simulate("case1", overrides={"wind.mean": [5.0, 0.0, 0.0]})
    assert str(exc.value).startswith("wind.mean")
    # the rigid body without drag: rejected too
    with pytest.raises(ftsc.ConfigError, match="drag"):
        ftsc.simulate("case1", overrides={"plant.model": "rigid-body", "wind.mean": [5.0, 0.0, 0.0]})
