"""Shared fixtures: the paper's runs, simulated once per test session."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest

import ftsc


@pytest.fixture(scope="session")
def paper_runs() -> dict[str, ftsc.SimResult]:
    return {name: ftsc.simulate(name) for name in ("case1", "case1-tsmc", "case2", "case2-do")}
