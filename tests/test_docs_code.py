"""The Python code that README.md and the pages of docs/ show is run, page by page.

A reader copies these blocks, so each page's blocks are run in order in one
namespace (a later block may use an earlier one's names), in a fresh folder, with
the batch sizes made small (``SMALLER``: the calls and their arguments are the
page's, only the counts shrink) and what a page takes as the reader's own given
first (``GIVEN``: a TOML file, a scenario). A block that cannot run as written,
because it stands for the reader's own code or a server, is listed in
``FRAGMENTS`` with the placeholder that makes it one; the test fails if that
placeholder leaves the block, so the list cannot hide a block that has become
runnable. Where a page states what its code gives (docs/loop.md's contract,
docs/rotorpy.md's errors), ``CHECKS`` holds it to that.
"""

from __future__ import annotations

import contextlib
import io
import re
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md", *(f"docs/{p.name}" for p in sorted((ROOT / "docs").glob("*.md")))]
BLOCK = re.compile(r"^( *)```python\n(.*?)^ *```", re.S | re.M)

# (page, block index) → the text in it that stands for something a reader supplies
FRAGMENTS = {
    ("README.md", 2): 'Client("tcp://scheduler:8786")',
    ("docs/loop.md", 0): "my_sim.",
    ("docs/loop.md", 1): "my_controller(",
    ("docs/loop.md", 3): "\n...\n",
    ("docs/loop.md", 4): "ftsc.Recorder(...)",
    ("docs/montecarlo.md", 3): '== "diverged"',
    ("docs/montecarlo.md", 4): 'Client("tcp://scheduler:8786")',
    ("docs/rotorpy.md", 1): '"L": |r_i|',
}

# page → (text, its smaller stand-in); each must occur on its page
SMALLER = {
    "README.md": [("10_000", "40"), ("trials=200", "trials=3"), ("n=32", "n=4")],
    "docs/montecarlo.md": [("10_000", "40")],
    "docs/gym.md": [("10_000", "16"), ("QuadrotorVectorEnv(1000", "QuadrotorVectorEnv(16")],
    "docs/tuning.md": [("trials=200", "trials=3"), ("n=32", "n=4"), ("compare(n=200)", "compare(n=4)")],
}


# page → code that gives what the page takes as the reader's: run first, in the
# page's namespace
GIVEN = {
    "README.md": 'import ftsc\nftsc.Scenario.builtin("case2").to_toml("my.toml")',
    "docs/loop.md": (
        "import ftsc\n"
        'sc = ftsc.Scenario.builtin("helix").replace({"simulation.control_rate": 100.0, "simulation.duration": 2.0})\n'
        "steps = 200"
    ),
}


def _the_contract(ns: dict[str, Any], printed: str) -> None:
    # docs/loop.md's claim for its contract loop: simulate's state, bit for bit
    import numpy as np

    import ftsc

    plant, sc = ns["plant"], ns["sc"]
    assert plant.t == sc["simulation.duration"]
    res = ftsc.simulate(sc)
    last = np.concatenate([res.position[-1], res.attitude[-1], res.velocity[-1], res.attitude_rate[-1]])
    np.testing.assert_array_equal(plant.state, last)


def _rotorpy_rates(ns: dict[str, Any], printed: str) -> None:
    # the block's closing comment quotes what it prints: ‖e‖ at 2, 4, 6 s per rate
    number = r"([\d.e+-]+)"
    quoted = re.findall(rf"(\d+ Hz|continuous): {number}, {number}, {number}", comments("docs/rotorpy.md", 2))
    shown = {line.split()[0]: re.findall(r"'([^']+)'", line) for line in printed.splitlines() if line[:1].isdigit()}
    assert len(quoted) == 3, quoted
    for (rate, *values), key in zip(quoted, ("100.0", "500.0", "0.0")):
        assert shown.get(key) == values, f"docs/rotorpy.md quotes {rate}: {values}; the code prints {shown.get(key)}"


def _speed_page(ns: dict[str, Any], printed: str) -> None:
    assert [r.success for r in ns["results"]] == [True, True, True]


# page → a check of what its blocks left behind (namespace, printed text)
CHECKS: dict[str, Callable[[dict[str, Any], str], None]] = {
    "docs/rotorpy.md": _rotorpy_rates,
    "docs/performance.md": _speed_page,
    "docs/loop.md": _the_contract,
}


def blocks(page: str) -> list[str]:
    return [textwrap.dedent(code) for _, code in BLOCK.findall((ROOT / page).read_text(encoding="utf-8"))]


def comments(page: str, index: int) -> str:
    return "\n".join(line for line in blocks(page)[index].splitlines() if line.lstrip().startswith("#"))


def test_every_fragment_still_holds_its_placeholder():
    for (page, index), placeholder in FRAGMENTS.items():
        found = blocks(page)
        assert index < len(found), f"{page} has no Python block {index}"
        assert placeholder in found[index], (
            f"{page}, Python block {index}: {placeholder!r} is gone; run the block (drop it from FRAGMENTS) "
            "or list its new placeholder"
        )


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p)])
def test_the_page_s_code_runs(page: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    namespace: dict[str, Any] = {}
    if page in GIVEN:
        exec(GIVEN[page], namespace)
    out = io.StringIO()
    ran = 0
    try:
        for index, code in enumerate(blocks(page)):
            if (page, index) in FRAGMENTS:
                continue
            for text, smaller in SMALLER.get(page, []):
                code = code.replace(text, smaller)
            with contextlib.redirect_stdout(out):
                exec(compile(code, f"{page}, Python block {index}", "exec"), namespace)
            ran += 1
    finally:
        plt.close("all")
    assert ran, f"{page}: every block is a fragment"
    if page in CHECKS:
        CHECKS[page](namespace, out.getvalue())


@pytest.mark.parametrize("page", sorted(SMALLER))
def test_each_smaller_count_is_on_its_page(page: str):
    code = "\n".join(blocks(page))
    for text, _ in SMALLER[page]:
        assert text in code, f"{page}: {text!r} is no longer in its code; update SMALLER"
