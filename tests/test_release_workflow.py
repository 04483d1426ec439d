"""The release workflow (.github/workflows/release.yml) is valid YAML, names every
target issue #15 asks for, and tests every wheel it builds before publishing."""

from __future__ import annotations

from pathlib import Path

import pytest

yaml = pytest.importorskip("yaml")  # PyYAML comes with the test extra (dask needs it)

WORKFLOW = Path(__file__).resolve().parents[1] / ".github" / "workflows" / "release.yml"


@pytest.fixture(scope="module")
def workflow():
    return yaml.safe_load(WORKFLOW.read_text(encoding="utf-8"))


def _targets(job):
    return {entry["target"] for entry in job.get("strategy", {}).get("matrix", {}).get("include", [])}


def test_every_platform_and_the_sdist(workflow):
    jobs = workflow["jobs"]
    assert _targets(jobs["linux"]) == {"x86_64", "aarch64"}
    assert _targets(jobs["musllinux"]) == {"x86_64", "aarch64"}
    assert _targets(jobs["macos"]) == {"x86_64", "aarch64"}
    windows = [s for s in jobs["windows"]["steps"] if s.get("uses", "").startswith("PyO3/maturin-action")]
    assert windows and windows[0]["with"]["target"] == "x64"
    sdist = [s for s in jobs["sdist"]["steps"] if s.get("uses", "").startswith("PyO3/maturin-action")]
    assert sdist[0]["with"]["command"] == "sdist"
    musl = [s for s in jobs["musllinux"]["steps"] if s.get("uses", "").startswith("PyO3/maturin-action")]
    assert musl[0]["with"]["manylinux"].startswith("musllinux")


def test_each_build_job_tests_what_it_built_and_publish_waits_for_all(workflow):
    jobs = workflow["jobs"]
    builders = {"linux", "musllinux", "macos", "windows", "sdist"}
    for name in builders:
        runs = " ".join(s.get("run", "") for s in jobs[name]["steps"])
        assert "pytest" in runs and "pip install dist/" in runs, name
    assert set(jobs["publish"]["needs"]) == builders
    assert jobs["publish"]["permissions"]["id-token"] == "write"
    # the wheels are abi3: one per platform serves CPython 3.10 and later
    cargo = (WORKFLOW.parents[2] / "rust" / "ftsc-py" / "Cargo.toml").read_text(encoding="utf-8")
    assert '"abi3-py310"' in cargo
