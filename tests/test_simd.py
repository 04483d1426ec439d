"""The compiled copies of the closed loop (docs/architecture.md, "Dispatch"): which
one runs is a speed choice only. Every copy the CPU can run gives the same bits as
the crate's baseline, for single runs and blocks; ``FTSC_SIMD`` picks a copy, and a
bad value is a ConfigError naming it. Each copy runs in its own process (the choice
is made once per process)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap

import pytest

from ftsc import _core

# a sampled batch (blocks of eight) and one run of each kind of scenario, as hashes
_PROBE = textwrap.dedent(
    """
    import hashlib, json
    import numpy as np
    import ftsc
    from ftsc import _core

    def h(a):
        return hashlib.sha256(np.ascontiguousarray(a, dtype=np.float64).tobytes()).hexdigest()[:16]

    out = {"paths": _core.simd_paths()}
    for name in ("case2-do", "hover-wind"):
        r = ftsc.simulate(name, simulation__duration=2.0)
        out[name] = h(r.data)
    mc = ftsc.monte_carlo(
        ftsc.Scenario.builtin("hover-wind").replace(simulation__duration=1.0), 16, seed=3,
        vary={"plant.m": ftsc.relative(0.2)}, progress=False, threads=1,
    )
    out["batch"] = h(np.stack([mc.metric(m) for m in ftsc.schema.METRICS]))
    print(json.dumps(out))
    """
)


def _probe(simd: str | None) -> dict:
    env = dict(os.environ)
    env.pop("FTSC_SIMD", None)
    if simd is not None:
        env["FTSC_SIMD"] = simd
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_choice_is_reported():
    paths = _core.simd_paths()
    assert set(paths) == {"single", "block", "reason", "available", "gathers"}
    # the project's builds apply .cargo/config.toml: no hardware gathers, so the
    # AVX-512 blocks are the fastest wherever the CPU has them
    assert paths["gathers"] is False
    if "avx512" in paths["available"] and paths["reason"] != "FTSC_SIMD":
        assert paths["block"] == "avx512"
    assert paths["available"][-1] == "baseline"
    assert paths["single"] in paths["available"] and paths["block"] in paths["available"]
    # single runs take the copy blocks take (their padded powers fill a 512-bit vector)
    assert paths["single"] == paths["block"]
    assert paths["reason"] in {"auto", "cpu model", "FTSC_SIMD"}


def test_every_copy_gives_the_same_bits():
    available = _core.simd_paths()["available"]
    runs = {simd: _probe(simd) for simd in available}
    for simd, out in runs.items():
        assert out["paths"]["block"] == out["paths"]["single"] == simd
        assert out["paths"]["reason"] == "FTSC_SIMD"
        assert {k: v for k, v in out.items() if k != "paths"} == {
            k: v for k, v in runs["baseline"].items() if k != "paths"
        }, simd
    auto = _probe(None)
    assert auto["paths"]["reason"] in {"auto", "cpu model"}
    assert {k: v for k, v in auto.items() if k != "paths"} == {
        k: v for k, v in runs["baseline"].items() if k != "paths"
    }


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("avx3", r"FTSC_SIMD = 'avx3': one of auto, avx512, avx2, baseline"),
        ("sse9", r"FTSC_SIMD = 'sse9': one of auto"),
    ],
)
def test_a_bad_ftsc_simd_is_named(value, message):
    code = "import ftsc\ntry:\n    ftsc.simulate('case1', simulation__duration=0.1)\nexcept ftsc.ConfigError as e:\n    print(e)\n"
    env = dict(os.environ, FTSC_SIMD=value)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert re.match(message, done.stdout), done.stdout


def test_a_copy_the_cpu_lacks_is_named():
    available = _core.simd_paths()["available"]
    missing = [s for s in ("avx512", "avx2") if s not in available]
    if not missing:
        pytest.skip("this CPU runs every copy")
    code = "import ftsc\ntry:\n    ftsc.simulate('case1', simulation__duration=0.1)\nexcept ftsc.ConfigError as e:\n    print(e)\n"
    env = dict(os.environ, FTSC_SIMD=missing[0])
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert f"FTSC_SIMD = '{missing[0]}': this CPU runs only" in done.stdout, done.stdout + done.stderr
