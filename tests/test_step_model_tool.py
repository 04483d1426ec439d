"""The step-model tool of the benchmarks (``rust/ftsc-bench/tools/step_model.py``):
it picks an address that runs once a step, cuts one step out of lackey's log,
turns it into llvm-mca input, reads llvm-mca's reports (the format of llvm-mca
14, as printed for znver3), and finds the longest dependency chain of a step and
the loads the store buffer cannot forward, by hand-checkable cases."""

from __future__ import annotations

import collections
import subprocess
import sys
from pathlib import Path

import pytest
import script_module

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "rust" / "ftsc-bench" / "tools" / "step_model.py"


def _tool():
    return script_module.load(TOOL)


# llvm-mca -mcpu=znver3 -iterations=100 -timeline=false -instruction-info=false
# -bottleneck-analysis -resource-pressure=false, on four instructions
SUMMARY = """Iterations:        100
Instructions:      400
Total Cycles:      1004
Total uOps:        400

Dispatch Width:    6
uOps Per Cycle:    0.40
IPC:               0.40
Block RThroughput: 1.5


Cycles with backend pressure increase [ 77.79% ]
Throughput Bottlenecks:
  Resource Pressure       [ 12.50% ]
  Data Dependencies:      [ 77.79% ]
  - Register Dependencies [ 77.79% ]
  - Memory Dependencies   [ 0.00% ]
"""

# llvm-mca -iterations=1 -resource-pressure=true, its resource table cut to
# three groups: ALU (one unit), FPP45 (two), Load (two)
PRESSURE = """Iterations:        1
Instructions:      4
Total Cycles:      14

Resources:
[0]   - Zn3ALU0
[1.0] - Zn3FPP45
[1.1] - Zn3FPP45
[2.0] - Zn3Load
[2.1] - Zn3Load


Resource pressure per iteration:
[0]    [1.0]  [1.1]  [2.0]  [2.1]
1.00   2.00   3.00   1.00   -

Resource pressure by instruction:
[0]    [1.0]  [1.1]  [2.0]  [2.1]  Instructions:
 -      -     1.00    -      -     vmulsd\txmm0, xmm0, xmm1
 -     1.00   1.00   1.00    -     vaddsd\txmm0, xmm0, qword ptr [rip + 64]
 -     1.00   1.00    -      -     vmovsd\tqword ptr [rsp + 8], xmm0
1.00    -      -      -      -     shl\teax, 3
"""


def test_summary_reads_cycles_bound_and_bottlenecks():
    s = _tool().summary(SUMMARY)
    assert s["cycles"] == pytest.approx(10.04)
    assert s["instructions"] == 4
    assert s["bound"] == 1.5
    assert s["register dependencies"] == pytest.approx(77.79)
    assert s["resource pressure"] == pytest.approx(12.5)
    assert s["memory dependencies"] == 0.0


def test_summary_of_something_else_is_an_error():
    tool = _tool()
    with pytest.raises(tool.ToolError, match="Total Cycles"):
        tool.summary("Iterations: 3\nInstructions: 9\n")


def test_the_busiest_resource_is_per_unit_and_split_by_instruction():
    name, per_unit, by = _tool().busiest(PRESSURE)
    # ALU 1.0 on one unit, FPP45 (2 + 3) / 2 = 2.5, Load (1 + 0) / 2 = 0.5
    assert (name, per_unit) == ("Zn3FPP45", 2.5)
    assert by == collections.Counter({"vmulsd": 1.0, "vaddsd mem": 2.0, "vmovsd mem": 2.0, "shl": 0.0})


def test_a_report_without_resources_is_an_error():
    tool = _tool()
    with pytest.raises(tool.ToolError, match="resource"):
        tool.busiest(SUMMARY)


def test_the_trace_becomes_straight_line_code():
    text = {
        0x10: "vmulsd xmm0,xmm0,QWORD PTR [rip+0x20]        # 40 <T>",
        0x18: "jbe    30 <f+0x20>",
        0x1A: "nop    WORD PTR cs:[rax+rax*1+0x0]",
        0x20: "call   100 <libm::pow>",
        0x25: "shl    eax,0x3",
    }
    lines, kept = _tool().step_assembly([0x10, 0x18, 0x25, 0x10, 0x1A, 0x20], text)
    assert lines == [
        ".intel_syntax noprefix",
        "vmulsd xmm0,xmm0,QWORD PTR [rip+0x20]",
        "shl eax,0x3",
        "vmulsd xmm0,xmm0,QWORD PTR [rip+0x20]",
    ]
    assert kept == [0, 2, 3]


def test_an_address_outside_the_disassembly_is_an_error():
    tool = _tool()
    with pytest.raises(tool.ToolError, match="0x99"):
        tool.step_assembly([0x99], {0x10: "ret"})


@pytest.mark.parametrize(
    ("ins", "reads", "writes", "address"),
    [
        ("vaddpd ymm1,ymm2,YMMWORD PTR [rsp+0x40]", ["v2"], ["v1"], ["sp"]),
        ("vfmadd231pd ymm3,ymm13,ymm4", ["v3", "v13", "v4"], ["v3"], []),
        ("vmovsd QWORD PTR [rsp+0x70],xmm0", ["v0"], [], ["sp"]),
        ("vmovsd xmm7,QWORD PTR [r11+r9*1]", [], ["v7"], ["r11", "r9"]),
        ("shl r9d,0x3", ["r9"], ["r9", "flags"], []),
        ("mov rdi,QWORD PTR [rip+0xb7cad]", [], ["di"], []),
        ("vpextrd ecx,xmm2,0x2", ["v2"], ["c"], []),
        ("vucomisd xmm1,xmm4", ["v1", "v4"], ["flags"], []),
        ("cmovne rax,rcx", ["a", "c", "flags"], ["a"], []),
        ("vxorpd xmm7,xmm7,xmm7", [], ["v7"], []),
        ("vblendvpd xmm5,xmm5,XMMWORD PTR [rsp+0xd60],xmm4", ["v5", "v4"], ["v5"], ["sp"]),
    ],
)
def test_operands(ins, reads, writes, address):
    assert _tool().operands(ins) == (reads, writes, address)


def test_an_operand_loaded_from_memory_does_not_delay_the_register_one():
    # x0 += a constant in memory, step after step: llvm-mca's latency of 10
    # includes the load's 7, which does not wait for x0
    growth, _, _ = _tool().critical_path(["vaddsd xmm0,xmm0,QWORD PTR [rsp+0x10]"], [10], [[("L", 16, 8)]])
    assert growth == 3


def test_the_longest_chain_goes_through_memory_too():
    # a: x1 = x0 * x0 (3), stored (1), reloaded (8), b: x0 = x1 + … (3), and a
    # side chain that does not feed the next step
    lines = [
        "vmulsd xmm1,xmm0,xmm0",
        "vmovsd QWORD PTR [rsp+0x8],xmm1",
        "vmovsd xmm2,QWORD PTR [rsp+0x8]",
        "vaddsd xmm0,xmm2,xmm3",
        "vdivsd xmm4,xmm5,xmm5",
    ]
    latencies = [3, 1, 8, 3, 13]
    memory = [[], [("S", 1000, 8)], [("L", 1000, 8)], [], []]
    growth, start, path = _tool().critical_path(lines, latencies, memory, iterations=4)
    assert growth == 3 + 1 + 8 + 3
    assert [i for i, _ in path] == [0, 1, 2, 3]
    assert path[-1][1] - start == growth
    # one round trip through memory: the store (1) and the reload (8)
    assert _tool().round_trips(path, start, memory) == (1, 9.0)
    # without the memory (llvm-mca's view) nothing carries from a step into the next
    growth, _, _ = _tool().critical_path(lines, latencies, [[], [], [], [], []], iterations=4)
    assert growth == 0


def test_loads_that_span_stores_are_found():
    # a 16-byte and an 8-byte store, then loads over them; the last two
    # instructions store what the first one loads in the next step
    memory = [
        [("L", 2000, 16)],  # 0: the previous step's two stores: not forwarded
        [("S", 1000, 16)],  # 1
        [("S", 1016, 8)],  # 2
        [("L", 1000, 32)],  # 3: two stores and memory never stored: not forwarded
        [("L", 1008, 8)],  # 4: inside the 16-byte store: forwarded
        [("L", 1008, 16)],  # 5: half of each store: not forwarded
        [("M", 1016, 8)],  # 6: the 8-byte store itself: forwarded
        [("L", 5000, 8)],  # 7: nothing stored there
        [("S", 2000, 8)],  # 8
        [("S", 2008, 8)],  # 9
    ]
    tool = _tool()
    spans = tool.unforwarded_loads(memory)
    assert spans == {0: [(-2, 8), (-1, 8)], 3: [(1, 16), (2, 8)], 5: [(1, 16), (2, 8)]}
    # stores further back than the window have left the store buffer
    assert set(tool.unforwarded_loads(memory, window=2)) == {0, 3}
    assert tool.unforwarded_loads([[("S", 0, 8)], [("L", 0, 8)]]) == {}


def test_an_unforwarded_load_waits_for_every_older_instruction():
    # x0 is stored as two halves and loaded as one vector (8), then x0 = x1 + x2
    # (3): 12 cycles a step. The division beside it (13) feeds nothing, but the
    # load cannot be forwarded and waits until the stores retire, after it
    lines = [
        "vdivsd xmm4,xmm0,xmm0",
        "vmovsd QWORD PTR [rsp+0x8],xmm0",
        "vmovsd QWORD PTR [rsp+0x10],xmm0",
        "vmovupd xmm1,XMMWORD PTR [rsp+0x8]",
        "vaddsd xmm0,xmm1,xmm2",
    ]
    latencies = [13, 1, 1, 8, 3]
    memory = [[], [("S", 1000, 8)], [("S", 1008, 8)], [("L", 1000, 16)], []]
    tool = _tool()
    spans = tool.unforwarded_loads(memory)
    assert set(spans) == {3}
    assert tool.critical_path(lines, latencies, memory)[0] == 1 + 8 + 3
    assert tool.critical_path(lines, latencies, memory, unforwarded=spans)[0] == 13 + 8 + 3


def test_latencies_come_from_the_instruction_info():
    report = """Instruction Info:
[1]: #uOps
[2]: Latency

[1]    [2]    [3]    [4]    [5]    [6]    Instructions:
 1      3     0.50                        vmulsd\txmm0, xmm0, xmm1
 1      10    0.50    *                   vaddsd\txmm0, xmm0, qword ptr [rip + 64]
"""
    tool = _tool()
    assert tool.latencies(report, 2) == [3, 10]
    with pytest.raises(tool.ToolError, match="3"):
        tool.latencies(report, 3)


def test_one_step_is_cut_out_of_the_lackey_log():
    # the program is loaded at 0x108000; 0x200 marks a step, 0x100 is start-up code
    text = {0x100, 0x104, 0x200, 0x204, 0x208}
    log = [
        "==1== Lackey, an example Valgrind tool",
        "I  04001000,3",
        " L 1ffefff000,8",
        *[f"I  {0x108000 + a:08x},4" for a in (0x100, 0x104)],
    ]
    for step in range(4):
        log += [
            f"I  {0x108200:08x},4",
            f" S 1ffefff0{step}0,8",
            f"I  {0x108204:08x},4",
            " L 1ffefff008,8",
            " M 0000500000,4",
            f"I  {0x108208:08x},4",
        ]
    pcs, accesses = _tool().lackey_step(iter(log), 0x200, lambda pc: pc in text, warmup=1, confirm=3)
    assert pcs == [0x200, 0x204, 0x208]
    assert accesses == [[("S", 0x1FFEFFF010, 8)], [("L", 0x1FFEFFF008, 8), ("M", 0x500000, 4)], []]


def test_a_log_too_short_is_an_error():
    tool = _tool()
    log = [f"I  {0x108200:08x},4", f"I  {0x108204:08x},4"]
    with pytest.raises(tool.ToolError, match="passes"):
        tool.lackey_step(iter(log), 0x200, lambda pc: pc in {0x200, 0x204}, warmup=5, confirm=1)


def test_the_marker_runs_once_a_step_inside_the_part():
    tool = _tool()
    costs = collections.Counter({0x100: 1000, 0x200: 1000, 0x300: 4000, 0x400: 1000})
    rk4 = [("ftsc_core::numerics::rk4::rk4_step_lanes<1>", "rk4.rs:10"), ("run", "run.rs:3")]
    chains = {
        0x100: [("ftsc_core::numerics::math::sig_channels<1, 6>", "math.rs:1")],
        0x200: rk4,
        0x300: rk4,
        0x400: rk4,
    }
    assert tool.once_per_step(costs, chains, 1000) == 0x200
    with pytest.raises(tool.ToolError, match="exactly 999 times"):
        tool.once_per_step(costs, chains, 999)


def test_missing_programs_are_named_before_any_tool_is_looked_for(tmp_path):
    r = subprocess.run(
        [sys.executable, str(TOOL), "--against", str(tmp_path / "other"), str(tmp_path / "none")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert f"no program at {tmp_path / 'none'}" in r.stderr
