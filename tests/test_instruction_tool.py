"""The instruction-count tool of the benchmarks (``rust/ftsc-bench/tools/instructions.py``)
reads callgrind's compressed output correctly: relative and repeated positions, the
inclusive cost of a call left out, other objects' instructions left out."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import script_module

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "rust" / "ftsc-bench" / "tools" / "instructions.py"


def _tool():
    return script_module.load(TOOL)


def test_callgrind_output_is_read_address_by_address(tmp_path):
    binary = tmp_path / "prog"
    binary.write_bytes(b"")
    out = tmp_path / "callgrind.out"
    # the format of valgrind's docs ("Callgrind Format Specification"), as
    # callgrind writes it with --dump-instr=yes: names defined once by id
    out.write_text(
        f"""# callgrind format
version: 1
creator: callgrind-3.19.0
positions: instr line
events: Ir
summary: 168

ob=(1) {binary}
fl=(1) src/main.rs
fn=(1) main
0x1000 10 5
+4 * 3
+4 11 2
cfn=(2) callee
calls=1 0x2000 20
* * 100
+3 * 1
ob=(2) /lib/x86_64-linux-gnu/libc.so.6
fl=(2) memcpy.S
fn=(3) memcpy
0x9000 1 50
ob=(1)
fl=(1)
fn=(2)
0x2000 20 7
-0x10 21 4
totals: 168
"""
    )
    costs = _tool().callgrind_costs(out, binary)
    # the call line (cost 100, at 0x1008) is the callee's inclusive cost: left out
    assert dict(costs) == {0x1000: 5, 0x1004: 3, 0x1008: 2, 0x100B: 1, 0x2000: 7, 0x1FF0: 4}


def test_names_and_line_tables():
    t = _tool()
    assert t.short("ftsc_core::numerics::math::sig_channels<1, 6>") == "sig_channels"
    assert t.short("<ftsc_core::x::Step<1, 26, P<1>, R> as System<F<1>, 26>>::rhs") == "rhs"
    assert t.has_line("/work/src/math.rs:287")
    assert t.has_line("/work/src/math.rs:287 (discriminator 3)")
    assert not t.has_line("??:0")
    assert not t.has_line("ftsc_core.cc2bf35784917047-cgu.0:?")


def test_missing_program_is_a_clear_error(tmp_path):
    # checked before valgrind is looked for: this runs without it too
    for argv in ([str(tmp_path / "nothing")], ["--against", str(tmp_path / "other"), sys.executable]):
        r = subprocess.run([sys.executable, str(TOOL), *argv], capture_output=True, text=True)
        assert r.returncode == 2, r.stderr
        assert "no program at" in r.stderr and "Traceback" not in r.stderr


def test_output_without_instruction_addresses_is_a_clear_error(tmp_path):
    out = tmp_path / "callgrind.out"
    out.write_text("positions: line\nevents: Ir\nfn=(1) main\n10 5\n")
    tool = _tool()
    with pytest.raises(tool.ToolError, match="dump-instr"):
        tool.callgrind_costs(out, tmp_path / "prog")


def test_two_builds_side_by_side():
    from collections import Counter

    t = _tool()
    first = Counter({"sig_channels": 2000, "stage": 400, "atan2_f": 300})
    second = Counter({"sig_channels": 1800, "stage": 400, "asin_f": 500})
    lines = t.table(first, 2700, 100.0, 10, against=second)
    # largest of the two counts first; a row only one build has counts 0 in the other
    assert [line.split()[-1] for line in lines[1:]] == ["sig_channels", "asin_f", "stage", "atan2_f"]
    assert lines[1].split()[:3] == ["20.0", "18.0", "-2.0"]
    assert lines[2].split()[:3] == ["0.0", "5.0", "+5.0"]
    assert lines[4].split()[:3] == ["3.0", "0.0", "-3.0"]
    alone = t.table(first, 2700, 1.0, 2)
    assert len(alone) == 3 and alone[1].split() == ["2000.0", "74.1%", "sig_channels"]
