"""examples/se3_controller.py: a controller written in plain numpy (Lee, Leok &
McClamroch's SE(3) tracking controller) flies ftsc's rigid body on the helix.
Checked against physics (the drag-induced steady error of a PD loop on a
circle), against ftsc's own reference and kinematics (written independently in
the example), and the script writes its figure."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import script_module

import ftsc

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def se3():
    return script_module.load(EXAMPLES / "se3_controller.py")


@pytest.fixture(scope="module")
def calm(se3):
    sc = se3.scenario(wind=False)
    return sc, se3.fly_se3(sc)


def test_it_tracks_the_helix_in_calm_air_with_the_drag_error_of_a_pd_loop(se3, calm):
    sc, res = calm
    assert res.success and res.t[-1] == pytest.approx(sc["simulation.duration"])
    error = res.position - res.position_ref
    assert np.linalg.norm(error[-1]) < 0.03  # a few cm
    # Without integral action the loop settles where the feedback balances the
    # drag: the vehicle moves at v = r ω horizontally (turning at ω) and climbs at
    # c; linear drag per body axis (body nearly level) gives −c_h v and −c_z c.
    # With m ë + kv ė + kx e = F, a force turning at ω leaves |e| = |F| / |kx − m ω²
    # + i ω kv| horizontally, a constant one F / kx vertically.
    ctrl = se3.SE3Controller(sc)
    ref, drag = sc["reference"], sc["plant.drag_linear"]
    w, speed = ref["omega"], ref["radius"] * ref["omega"]
    horizontal = drag[0] * speed / abs(complex(ctrl.kx - ctrl.m * w * w, w * ctrl.kv))
    vertical = -drag[2] * ref["climb_rate"] / ctrl.kx
    late = res.t > 10.0  # ten time constants of the position loop
    np.testing.assert_allclose(np.linalg.norm(error[late, :2], axis=1), horizontal, rtol=0.1)
    np.testing.assert_allclose(error[late, 2], vertical, rtol=0.1)
    assert horizontal > 0.01 and vertical < -0.004
    # and its direction: e = F / (kx − m ω² + i ω kv) with F = −c_h v, as complex
    # numbers x + i y (the error turns with the velocity, behind it by the phase)
    ref_v = np.array([se3.HelixReference(ref).position(t)[1] for t in res.t[late]])
    predicted = -drag[0] * (ref_v[:, 0] + 1j * ref_v[:, 1]) / complex(ctrl.kx - ctrl.m * w * w, w * ctrl.kv)
    got = error[late, 0] + 1j * error[late, 1]
    assert np.max(np.abs(got - predicted)) < 0.1 * horizontal


def test_its_reference_and_kinematics_are_ftscs(se3, calm):
    # the example writes docs/references.md's helix again; the recorder samples the
    # core's: the same to rounding
    sc, res = calm
    ref = se3.HelixReference(sc["reference"])
    want = np.array([ref.position(t)[0] for t in res.t])
    np.testing.assert_allclose(res.position_ref, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.attitude_ref[:, 2], [ref.yaw(t) for t in res.t], rtol=1e-13)
    # R e3 of its rotation is the thrust direction of (4); its body rates are the plant's
    rng = np.random.default_rng(1)
    for eta in rng.uniform(-1.0, 1.0, (5, 3)):
        f, t, p = eta
        thrust_axis = [
            math.cos(f) * math.sin(t) * math.cos(p) + math.sin(f) * math.sin(p),
            math.cos(f) * math.sin(t) * math.sin(p) - math.sin(f) * math.cos(p),
            math.cos(f) * math.cos(t),
        ]
        np.testing.assert_allclose(se3.rotation(eta)[:, 2], thrust_axis, atol=1e-15)
        np.testing.assert_allclose(se3.euler(se3.rotation(eta)), eta, atol=1e-12)
    plant = ftsc.Plant(sc)
    plant.step(rotor_speed=[860.0, 850.0, 840.0, 855.0], duration=0.3)
    y = plant.state
    np.testing.assert_allclose(se3.body_rates(y[3:6], y[9:12]), plant.body_rates, rtol=1e-12, atol=1e-15)
    # its mixer is (6) with rotor i at +x, +y, −x, −y
    ctrl = se3.SE3Controller(sc)
    np.testing.assert_allclose(ctrl.mixer @ ctrl.inverse, np.eye(4), atol=1e-9)


def test_it_stays_bounded_in_dryden_wind_next_to_ftsc(se3):
    sc = se3.scenario(wind=True, duration=12.0)
    assert sc["wind.turbulence.intensity"] == "moderate"
    mine, theirs = se3.fly_se3(sc), se3.fly_ftsc(sc)
    for res in (mine, theirs):
        error = np.linalg.norm(res.position - res.position_ref, axis=1)
        assert res.success and error.max() < 0.5 and error[res.t > 6.0].max() < 0.15
    # the FTSC loop of the example is the contract loop: simulate's run, recorded
    # every control period
    sim = ftsc.simulate(sc, simulation__record_every=10)
    np.testing.assert_array_equal(theirs.data, sim.data)
    # both are SimResults with ftsc's metrics, side by side
    table = ftsc.compare({"se3": mine, "ftsc": theirs}, metrics=["IAE"])
    assert np.isfinite(table["se3"]).all() and np.isfinite(table["ftsc"]).all()


def test_the_script_writes_its_figure(se3, tmp_path, capsys):
    path = tmp_path / "se3.png"
    results = se3.main([str(path), "--duration", "3"])
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 20_000
    assert set(results) == {"SE(3), Lee et al.", "FTSC + DO"}
    out = capsys.readouterr().out
    assert "final |P − P_d|" in out and str(path) in out
