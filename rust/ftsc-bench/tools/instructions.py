"""Where a closed loop's instructions go: callgrind's count per part of the loop.

A timing on a shared box drifts by tens of per cent from one hour to the next;
an instruction count does not drift at all. This script runs a program of
ftsc-bench under `valgrind --tool=callgrind`, takes the number of instructions
executed at every address, and charges each address to a part of the loop by
the chain of functions inlined at it (`addr2line -i`): the innermost frame
whose name is one of the parts (`sig_channels`, `atan2`, `rk4_step_lanes`, …).
Everything of the RK4 stage is inlined into one function, so a plain
per-function profile shows one line; the inline chains are what tell the parts
apart. It needs a build with line tables::

    CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_TARGET_DIR=/tmp/prof \\
        cargo build --release -p ftsc-bench --example profile_single
    python rust/ftsc-bench/tools/instructions.py --per 1000 \\
        /tmp/prof/release/examples/profile_single 1 1

(`profile_single 1 1` is one 1 s run of 1,000 steps, so `--per 1000` gives
instructions per RK4 step.) `--inner` lists the innermost inlined functions
instead of the parts, `--mnemonics` the instruction mix (by `objdump`), and
`--against OTHER` runs a second build with the same arguments and prints both
counts and their difference row by row: a change's cost, free of noise.
BENCHMARKS.md ("Where a single run's instructions go") has what it found.
Needs `valgrind`, `addr2line` and `objdump` (binutils) on the PATH.
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

# The parts of a closed-loop step, most specific first where one inlines into
# another: an instruction is charged to the innermost frame named here.
PARTS = (
    "sig_channels",
    "sin_cos_angles",
    "sin_f",
    "asin_f",
    "atan2_f",
    "decouple",
    "feedback",
    "estimate",
    "derivative",
    "drift",
    "command",
    "actuate",
    "rates",
    "measure",
    "sample",
    "step_control",
    "write_row",
    "axpy_lanes",
    "rk4_step_lanes",
    "evaluate_offset",
    "stage",
    "run",
)


class ToolError(Exception):
    """A failure with a message for the user, and the exit status."""

    def __init__(self, message: str, status: int = 1):
        super().__init__(message)
        self.status = status


def short(name: str) -> str:
    """`ftsc_core::x::Y<N, P>::name` → `name` (generic arguments dropped)."""
    while True:
        stripped = re.sub(r"<[^<>]*>", "", name)
        if stripped == name:
            break
        name = stripped
    return name.rsplit("::", 1)[-1]


def _position(token: str, previous: int) -> int:
    # callgrind compresses positions: "*" is the previous one, "+n" / "-n" are
    # relative to it, anything else is absolute (decimal or 0x-hex)
    if token == "*":
        return previous
    if token[0] in "+-":
        return previous + int(token, 0)
    return int(token, 0)


def callgrind_costs(out: Path, binary: Path) -> collections.Counter[int]:
    """Instructions executed at each address of `binary` (self cost, calls excluded)."""
    costs: collections.Counter[int] = collections.Counter()
    names: dict[str, str] = {}
    positions = ["instr"]
    instr = 0
    ours = False
    previous = [0]
    skip_next = False
    target = binary.resolve()
    for raw in out.read_text().splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("positions:"):
            positions = line.split(":", 1)[1].split()
            if "instr" not in positions:
                raise ToolError(f"{out} has no instruction addresses (callgrind needs --dump-instr=yes)")
            instr = positions.index("instr")
            previous = [0] * len(positions)
            continue
        key, sep, value = line.partition("=")
        if sep and key.isalpha():
            # "ob=(3) /path" defines id 3, a later "ob=(3)" refers to it
            m = re.match(r"\((\d+)\)\s*(.*)", value)
            if m:
                ident, text = m.groups()
                if text:
                    names[key[-2:] + ident] = text
                value = names.get(key[-2:] + ident, text)
            if key == "ob":
                ours = Path(value).resolve() == target
            elif key == "calls":
                skip_next = True  # the next cost line is the call's inclusive cost
            continue
        if not (line[0].isdigit() or line[0] in "+-*"):
            continue
        fields = line.split()
        if len(fields) <= len(positions):
            continue
        for i, token in enumerate(fields[: len(positions)]):
            previous[i] = _position(token, previous[i])
        if skip_next:
            skip_next = False
            continue
        if ours:
            costs[previous[instr]] += int(fields[len(positions)])
    return costs


def inline_chains(binary: Path, addresses: list[int]) -> dict[int, list[tuple[str, str]]]:
    """`(function, file:line)` inlined at each address, innermost first (`addr2line -i`)."""
    chains: dict[int, list[tuple[str, str]]] = {}
    for start in range(0, len(addresses), 4000):
        chunk = addresses[start : start + 4000]
        text = subprocess.run(
            ["addr2line", "-a", "-f", "-i", "-C", "-e", str(binary), *map(hex, chunk)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.splitlines()
        current = None
        i = 0
        while i < len(text):
            if text[i].startswith("0x"):
                current = int(text[i], 16)
                chains[current] = []
                i += 1
                continue
            chains[current].append((text[i], text[i + 1]))
            i += 2
    return chains


# what addr2line prints for an address it knows nothing of
UNKNOWN = [("??", "??:0")]


def has_line(location: str) -> bool:
    """`file.rs:42` (or `file.rs:42 (discriminator 3)`), not `??:0` or `unit.cgu.0:?`."""
    m = re.search(r":(\d+)", location)
    return bool(m) and m.group(1) != "0"


def disassembly(binary: Path) -> dict[int, str]:
    """Each address's instruction, Intel syntax (objdump)."""
    listing = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", "-M", "intel", str(binary)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    text = {}
    for line in listing.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S.*)", line)
        if m:
            text[int(m.group(1), 16)] = m.group(2)
    return text


def mnemonics(binary: Path, costs: collections.Counter[int]) -> collections.Counter[str]:
    """Executed instructions by mnemonic."""
    text = disassembly(binary)
    mix: collections.Counter[str] = collections.Counter()
    for address, n in costs.items():
        mix[text[address].split(maxsplit=1)[0] if address in text else "?"] += n
    return mix


def run_callgrind(binary: Path, args: list[str]) -> tuple[collections.Counter[int], str]:
    """`(instructions executed at each address of binary, the program's output)`
    of one run under callgrind."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        run = subprocess.run(
            ["valgrind", "--tool=callgrind", "--dump-instr=yes", f"--callgrind-out-file={out}", str(binary), *args],
            capture_output=True,
            text=True,
        )
        if run.returncode != 0 or not out.exists():
            raise ToolError(f"{run.stderr[-2000:]}\nvalgrind exited with {run.returncode} on {binary}")
        return callgrind_costs(out, binary), run.stdout.strip()


def count(binary: Path, args: list[str], by: str) -> tuple[collections.Counter[str], int, str]:
    """`(instructions by row, total, the program's output)` of one run of `binary`.

    `by` is ``"part"``, ``"inner"`` (innermost inlined function) or ``"mnemonic"``.
    """
    costs, output = run_callgrind(binary, args)
    total = sum(costs.values())
    if total == 0:
        raise ToolError(f"callgrind counted no instruction in {binary}")
    if by == "mnemonic":
        return mnemonics(binary, costs), total, output
    chains = inline_chains(binary, sorted(costs))
    located = sum(n for ad, n in costs.items() if has_line(chains.get(ad, UNKNOWN)[0][1]))
    if located < 0.5 * total:
        raise ToolError(f"{binary} has no line tables; build it with CARGO_PROFILE_RELEASE_DEBUG=line-tables-only")
    rows: collections.Counter[str] = collections.Counter()
    for address, n in costs.items():
        frames = [short(f) for f, _ in chains.get(address, UNKNOWN)]
        if by == "inner":
            rows[frames[0]] += n
        else:
            rows[next((f for f in frames if f in PARTS), "(outside the parts)")] += n
    return rows, total, output


def table(
    rows: collections.Counter[str], total: int, per: float, top: int, against: collections.Counter[str] | None = None
) -> list[str]:
    """The printed rows: per unit and share, and with `against` (a second
    program's rows) both counts per unit and their difference, largest first."""
    if against is None:
        lines = [f"{'per unit':>10}  {'share':>6}  row"]
        for name, n in rows.most_common(top):
            lines.append(f"{n / per:10.1f}  {100 * n / total:5.1f}%  {name}")
        return lines
    other = against
    names = sorted(set(rows) | set(other), key=lambda k: (-max(rows[k], other[k]), k))[:top]
    lines = [f"{'first':>10}  {'second':>10}  {'second - first':>14}  row"]
    for name in names:
        a, b = rows[name] / per, other[name] / per
        lines.append(f"{a:10.1f}  {b:10.1f}  {b - a:+14.1f}  {name}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per", type=float, default=1.0, help="divide the counts by this (e.g. the steps run)")
    ap.add_argument("--inner", action="store_true", help="by innermost inlined function, not by part")
    ap.add_argument("--mnemonics", action="store_true", help="the instruction mix")
    ap.add_argument("--top", type=int, default=40, help="rows to print")
    ap.add_argument(
        "--against", type=Path, metavar="BINARY", help="a second build, run with the same arguments: both side by side"
    )
    ap.add_argument("binary", type=Path)
    ap.add_argument("args", nargs=argparse.REMAINDER, help="the program's arguments")
    a = ap.parse_args(argv)
    for program in (a.binary, a.against):
        if program is not None and not program.is_file():
            print(f"error: no program at {program}", file=sys.stderr)
            return 2
    for tool in ("valgrind", "addr2line", "objdump"):
        if shutil.which(tool) is None:
            print(f"error: `{tool}` is not on the PATH (Debian: apt install valgrind binutils)", file=sys.stderr)
            return 2
    by = "mnemonic" if a.mnemonics else "inner" if a.inner else "part"
    try:
        rows, total, output = count(a.binary, a.args, by)
        print(output)
        against, against_total = None, 0
        if a.against is not None:
            against, against_total, other_output = count(a.against, a.args, by)
            print(other_output)
    except ToolError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.status
    print(f"{a.binary}: {total:,} instructions, {total / a.per:,.1f} per unit (--per {a.per:g})")
    if against is not None:
        print(f"{a.against}: {against_total:,} instructions, {against_total / a.per:,.1f} per unit")
    print("\n".join(table(rows, total, a.per, a.top, against)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
