"""ftsc.distributions: the three forms of a distribution give one spec, the string
form is the scenario files' (and the core's messages'), syntax and path errors
are the front's, parameter errors the core's."""

from __future__ import annotations

import math

import pytest

import ftsc
from ftsc import ConfigError
from ftsc.distributions import parse, vary_spec

SC = ftsc.Scenario.builtin("case2-do")


@pytest.mark.parametrize(
    "python, text, table, spec",
    [
        (
            ftsc.uniform(1, 2),
            "uniform(1, 2)",
            {"dist": "uniform", "low": 1, "high": 2},
            {"dist": "uniform", "low": 1.0, "high": 2.0},
        ),
        (
            ftsc.normal(0, 1, low=0),
            "normal(0, 1, low=0)",
            {"dist": "normal", "mean": 0, "sd": 1, "low": 0},
            {"dist": "normal", "mean": 0.0, "sd": 1.0, "low": 0.0},
        ),
        (
            ftsc.normal(2.5, 0.5, high=3),
            "normal(2.5, 0.5, high=3)",
            {"dist": "normal", "mean": 2.5, "sd": 0.5, "high": 3},
            {"dist": "normal", "mean": 2.5, "sd": 0.5, "high": 3.0},
        ),
        (
            ftsc.relative(0.2),
            "relative(0.2)",
            {"dist": "relative", "fraction": 0.2},
            {"dist": "relative", "fraction": 0.2},
        ),
        (
            ftsc.choice([5, 7, 9]),
            "choice([5, 7, 9])",
            {"dist": "choice", "values": [5, 7, 9]},
            {"dist": "choice", "values": [5.0, 7.0, 9.0]},
        ),
    ],
)
def test_three_forms_one_spec(python, text, table, spec):
    assert python.spec() == spec
    assert parse("f", text) == python and parse("f", table) == python and parse("f", python) is python
    # str() is the form scenario files (and the core's messages) use
    assert str(python) == text


def test_relative_takes_a_plus_minus():
    assert parse("f", "relative(±0.1)") == ftsc.relative(0.1)


@pytest.mark.parametrize(
    "spec, message",
    [
        (
            "gauss(1, 2)",
            "f = 'gauss(1, 2)': unknown distribution 'gauss' (the distributions: uniform, normal, relative, choice)",
        ),
        ({"dist": "beta", "a": 1}, "unknown distribution 'beta'"),
        ("uniform(1", "f = 'uniform(1': not a distribution"),
        ("uniform", "f = 'uniform': not a distribution (not a call)"),
        ("uniform(1, 2, 3)", "not a distribution"),
        ({"dist": "uniform", "low": 1}, "not a distribution"),
        (3, "f = 3: not a distribution (a int)"),
    ],
)
def test_syntax_errors_are_the_fronts(spec, message):
    with pytest.raises(ConfigError) as info:
        parse("f", spec)
    assert message in str(info.value)


def test_vary_spec_is_the_cores_list():
    got = vary_spec(SC, {"plant.m": "relative(0.2)", "disturbance.0.amplitude": ftsc.normal(2, 0.5, low=0)})
    assert got == [
        {"path": "plant.m", "dist": {"dist": "relative", "fraction": 0.2}},
        {"path": "disturbance.0.amplitude", "dist": {"dist": "normal", "mean": 2.0, "sd": 0.5, "low": 0.0}},
    ]


@pytest.mark.parametrize(
    "vary, message",
    [
        # parameters: the core's check, in the form the user wrote
        (
            {"vehicle.m": "uniform(2, 1)"},
            "montecarlo.vary.vehicle.m = uniform(2, 1): uniform(low, high) needs finite low < high",
        ),
        (
            {"vehicle.m": ftsc.normal(1, 1, low=2, high=1)},
            "montecarlo.vary.vehicle.m = normal(1, 1, low=2, high=1): the truncation bounds need low < high",
        ),
        (
            {"plant.Ix": {"dist": "relative", "fraction": 1}},
            "montecarlo.vary.plant.Ix = relative(1): relative(fraction) needs 0 <= fraction < 1",
        ),
        ({"vehicle.m": "choice([])"}, "montecarlo.vary.vehicle.m = choice([]): choice([...]) needs at least one value"),
        (
            {"vehicle.m": ftsc.uniform(0, math.inf)},
            "montecarlo.vary.vehicle.m = uniform(0, inf): the parameters must be finite",
        ),
        # paths: the front's, with the closest key suggested
        ({"vehicle.mas": "relative(0.1)"}, "montecarlo.vary.vehicle.mas: unknown key; did you mean 'm'?"),
        (
            {"reference.kind": "choice([1])"},
            "montecarlo.vary.reference.kind: reference.kind = 'constant' is not a number",
        ),
    ],
)
def test_checked_errors(vary, message):
    with pytest.raises(ConfigError) as info:
        vary_spec(SC, vary)
    assert str(info.value).startswith(message), str(info.value)


def test_a_scenario_file_keeps_the_string_form():
    sc = ftsc.Scenario(
        {
            "montecarlo": {
                "n": 4,
                "vary": {"plant.m": {"dist": "relative", "fraction": 0.25}, "initial.position.0": "normal(0.0, 0.1)"},
            }
        }
    )
    assert sc.montecarlo["vary"] == {"plant.m": "relative(0.25)", "initial.position.0": "normal(0, 0.1)"}
    with pytest.raises(ConfigError, match=r"^montecarlo.vary.plant.m = uniform\(3, 1\): uniform\(low, high\)"):
        ftsc.Scenario({"montecarlo": {"vary": {"plant.m": "uniform(3, 1)"}}})


@pytest.mark.parametrize(
    "spec,why",
    [
        ("relative(nan)", r"nan is not a finite number"),
        ("uniform(-inf, 2)", r"-inf is not a finite number"),
        ("uniform(a, b)", r"'a' is not a number"),
        ("uniform(±0.5, 0.7)", r"invalid character '±'"),
        ("relative(20%)", r"not a call of numbers, such as relative\(0\.2\); a percentage is a fraction: 20 % is 0\.2"),
        ("uniform(1 2)", r"invalid syntax\. Perhaps you forgot a comma\?\)"),
        ("uniform(1, 2", r"'\(' was never closed\)"),
        ("unifrom(1, 2)", None),
        ({"dist": "uniform", "low": 1, "hi": 2}, r"uniform\(\) has no parameter 'hi'; did you mean 'high'\?"),
        ("normal(0, 1, lo=0)", r"normal\(\) has no parameter 'lo'; did you mean 'low'\?"),
        ({"low": 1, "high": 2}, r"no 'dist' key, the distribution: uniform, normal, relative, choice"),
    ],
)
def test_a_malformed_distribution_says_what_is_wrong_with_it(spec, why):
    if why is None:  # a misspelt name: the closest one
        with pytest.raises(ftsc.ConfigError, match=r"unknown distribution 'unifrom'; did you mean 'uniform'\?"):
            ftsc.distributions.parse("plant.m", spec)
        return
    with pytest.raises(ftsc.ConfigError, match=rf"^plant\.m = .*: not a distribution \({why}") as info:
        ftsc.distributions.parse("plant.m", spec)
    assert "ast." not in str(info.value) and "object at 0x" not in str(info.value)


def test_a_plus_minus_sign_is_read_in_relative_only():
    parse = ftsc.distributions.parse
    assert parse("plant.m", "relative(±0.2)") == parse("plant.m", " relative( ±0.2)") == ftsc.relative(0.2)
