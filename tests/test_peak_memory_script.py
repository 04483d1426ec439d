"""benches/peak_memory.py reports its own process's peak, not its parent's."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benches" / "peak_memory.py"


def test_peak_is_the_scripts_own_when_launched_from_a_large_process():
    # 300 MB written here, so that they are resident in this process: the
    # child's getrusage would carry them over (Linux), its VmHWM does not
    ballast = b"\x01" * (300 * 2**20)
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "200", "0.1"], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    found = re.search(r"^200 runs of 0\.1 s in .*; peak RSS (\d+) MB \(after import: (\d+) MB\)", out)
    assert found, out
    peak, after_import = map(int, found.groups())
    # importing ftsc and numpy and 200 short runs take some tens of MB, not 300
    assert after_import <= peak < 200, out
    assert len(ballast) == 300 * 2**20
