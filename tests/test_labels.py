"""ftsc.labels: the one table of display labels — figure labels from the core's
symbols and units, metric and field units, symbols of the report."""

from __future__ import annotations

from ftsc import labels, schema


def test_figure_labels_are_the_cores_symbols_in_tex():
    assert labels.TEX_LABELS["position"] == ("$x$ [m]", "$y$ [m]", "$z$ [m]")
    assert labels.TEX_LABELS["torque"][0] == r"$\tau_x$ [N$\cdot$m]"
    assert labels.TEX_LABELS["disturbance"][3:] == (
        r"$d_\phi$ [rad/s$^2$]",
        r"$d_\theta$ [rad/s$^2$]",
        r"$d_\psi$ [rad/s$^2$]",
    )
    assert labels.TEX_LABELS["velocity"][0] == r"$\dot{x}$ [m/s]"
    assert labels.TEX_LABELS["disturbance_estimate"][0] == r"$\hat{D}_x$ [m/s$^2$]"
    assert labels.TEX_LABELS["rotor_speed"][3] == r"$\omega_4$ [rad/s]"
    assert labels.TIME_LABEL == "$t$ [s]"
    # one label per channel of every signal
    assert {k: len(v) for k, v in labels.TEX_LABELS.items()} == dict(schema.SIGNALS)
    assert labels.panel_label("virtual_control") == "virtual control [m/s$^2$]"
    assert labels.panel_label("disturbance") == "disturbance"  # m/s² and rad/s²: no one unit


def test_symbols_and_units_of_the_channels():
    assert labels.CHANNEL_SYMBOLS == {"x": "x", "y": "y", "z": "z", "phi": "φ", "theta": "θ", "psi": "ψ"}
    assert labels.CONTROL_SYMBOLS["tau_y"] == "τy" and labels.CONTROL_SYMBOLS["Uz"] == "Uz"
    assert [labels.channel_unit(c) for c in ("z", "psi", "Ux", "tau_z")] == ["m", "rad", "m/s²", "N·m"]


def test_metric_units_follow_the_channel_unit():
    # every metric of the core has a unit rule
    assert set(labels.METRIC_UNITS) == set(schema.METRICS)
    assert labels.metric_unit("IAE", "x") == "m·s"
    assert labels.metric_unit("ISE", "phi") == "rad²·s"
    assert labels.metric_unit("ITAE", "z") == "m·s²"
    assert labels.metric_unit("settling_time", "psi") == "s"
    assert labels.metric_unit("effort", "Ux") == "(m/s²)²·s"
    assert labels.metric_unit("effort", "tau_x") == "(N·m)²·s"
    assert labels.metric_unit("chattering", "tau_z") == "N·m"


def test_column_labels():
    assert labels.column_label("IAE.y") == "IAE.y [m·s]"
    assert labels.column_label("ISE.x", tex_units=True) == r"ISE.x [m$^2\cdot$s]"
    assert labels.column_label("plant.kM", tex_units=True) == r"plant.kM [N$\cdot$m/(rad/s)$^2$]"
    assert labels.column_label("initial.position.2") == "initial.position.2 [m]"
    assert labels.column_label("controller.position.alpha") == "controller.position.alpha"
    assert labels.column_label("IAE.Ux") == "IAE.Ux"  # not a channel of IAE
