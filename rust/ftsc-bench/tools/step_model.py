"""What one RK4 step waits for: the step's instructions run through a model of the CPU.

An instruction count (`instructions.py`) says how much work a step is, not what
it waits for: two builds that differ by a few per cent of instructions can take
the same time. This script records the instructions of one steady-state step of
a `profile_single` build in the order they execute, with the address of every
load and store (`valgrind --tool=lackey --trace-mem=yes`, from one pass of an
address that runs once a step to the next), and prints:

- the cycles a step takes in `llvm-mca`, LLVM's model of the CPU's pipelines,
  given the sequence as the body of a loop (step after step);
- the throughput bound: the cycles the busiest execution resource alone needs;
- the share of cycles in which register dependency chains and resource pressure
  hold instructions back (llvm-mca's bottleneck analysis);
- the busiest resource, and the instructions that keep it busy;
- the longest chain of dependencies from one step into the next, through
  registers and through memory (a load waits for the stores to its bytes, which
  llvm-mca does not model), each instruction taking llvm-mca's latency for it,
  with unlimited resources: no schedule can run a step in fewer cycles. Its
  cycles are split by the part of the loop each instruction was inlined from;
- the loads that read bytes of more than one recent store (or of a store and
  memory the store did not write), which the store buffer cannot forward: such
  a load waits until those stores have retired, so until every instruction
  before them is done. The chain is given again with that wait; `--forwarding`
  lists the loads.

A build with line tables (as for `instructions.py`) is needed to find the
address::

    CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_TARGET_DIR=/tmp/prof \\
        cargo build --release -p ftsc-bench --example profile_single
    python rust/ftsc-bench/tools/step_model.py /tmp/prof/release/examples/profile_single

The program runs as `profile_single 1 1` (1,000 steps) unless other arguments
follow it; `--steps` is the number of steps those arguments run. `--against
OTHER` models a second build after the first. Neither model knows caches or
branch prediction (branches are left out of the sequence), and latencies are
llvm-mca's: the figures compare builds and say what a step is bound by; they
are not timings. `-mcpu=native` by default; `--mcpu znver3` or `skylake-avx512`
model another CPU. BENCHMARKS.md ("What a single run's step waits for on Zen
3") has what it found. Needs `llvm-mca` (Debian: llvm), `valgrind`, `addr2line`
and `objdump` on the PATH.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Collection, Iterable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import instructions  # the sibling tool: callgrind costs, inline chains

ToolError = instructions.ToolError

# an address of this part that runs once a step marks where a step starts
MARKER_PART = "rk4_step_lanes"


def once_per_step(
    costs: collections.Counter[int], chains: dict[int, list[tuple[str, str]]], steps: int, part: str = MARKER_PART
) -> int:
    """The first address of `part` executed exactly `steps` times: once a step."""
    for address in sorted(costs):
        if costs[address] == steps and any(instructions.short(f) == part for f, _ in chains.get(address, [])):
            return address
    raise ToolError(
        f"no instruction of `{part}` ran exactly {steps} times; is --steps the number of steps the program runs?"
    )


def lackey_step(
    log: Iterable[str], mark: int, known: Callable[[int], bool], warmup: int, confirm: int = 20
) -> tuple[list[int], list[list[tuple[str, int, int]]]]:
    """One step out of `valgrind --tool=lackey --trace-mem=yes`'s log: the
    address (in the program's file) of each instruction from the `warmup`-th
    pass of `mark` to the next, and each one's memory accesses `(kind, address,
    size)`, kind L (load), S (store) or M (both). The program's load address is
    found from the first executed address that is `mark` in some mapping of
    the program whose next `confirm` instructions `known` (the disassembly)
    all holds."""
    if warmup < 1:
        raise ToolError(f"--warmup must be at least 1 (the first step also finds the load address), not {warmup}")
    pcs: list[int] = []
    accesses: list[list[tuple[str, int, int]]] = []
    base = None
    candidates: dict[int, int] = {}  # load address -> instructions checked
    passes = 0
    for line in log:
        kind = line[:2].strip()
        if kind == "I":
            address = int(line[3:].split(",", 1)[0], 16)
            if base is None:
                for b in list(candidates):
                    if known(address - b):
                        candidates[b] += 1
                        if candidates[b] == confirm:
                            base = b
                    else:
                        del candidates[b]
                if base is None and (address - mark) % 4096 == 0 and address >= mark:
                    candidates.setdefault(address - mark, 0)
                if base is None:
                    continue
                passes = 1  # the pass that confirmed the base
            pc = address - base
            if pc == mark:
                passes += 1
                if passes > warmup + 1:
                    return pcs, accesses
            if passes == warmup + 1:
                pcs.append(pc)
                accesses.append([])
        elif kind in ("L", "S", "M") and pcs and passes == warmup + 1:
            address, size = line[3:].split(",", 1)
            accesses[-1].append((kind, int(address, 16), int(size)))
    raise ToolError(f"the trace ended before {warmup + 2} passes of the step's first instruction")


def step_assembly(pcs: list[int], text: dict[int, str]) -> tuple[list[str], list[int]]:
    """The executed sequence as llvm-mca input, and where in `pcs` each of its
    instructions is: objdump's comments dropped, and branches, calls and no-ops left
    out (their targets mean nothing to a straight-line model, and they carry no
    data)."""
    lines = [".intel_syntax noprefix"]
    kept = []
    for position, pc in enumerate(pcs):
        if pc not in text:
            raise ToolError(f"address {pc:#x} of the trace is not in the disassembly")
        ins = re.sub(r"\s+", " ", text[pc].split("#", 1)[0].strip())
        op = ins.split(" ", 1)[0]
        if op.startswith(("j", "nop", "call", "ret", "endbr")):
            continue
        lines.append(ins)
        kept.append(position)
    return lines, kept


# general registers by the name of their widest form; vector registers as v0…v31
_GPR = {
    name: key
    for names, key in (
        (("rax", "eax", "ax", "al", "ah"), "a"),
        (("rbx", "ebx", "bx", "bl", "bh"), "b"),
        (("rcx", "ecx", "cx", "cl", "ch"), "c"),
        (("rdx", "edx", "dx", "dl", "dh"), "d"),
        (("rsi", "esi", "si", "sil"), "si"),
        (("rdi", "edi", "di", "dil"), "di"),
        (("rbp", "ebp", "bp", "bpl"), "bp"),
        (("rsp", "esp", "sp", "spl"), "sp"),
        *(((f"r{i}", f"r{i}d", f"r{i}w", f"r{i}b"), f"r{i}") for i in range(8, 16)),
    )
    for name in names
}
# the first operand is read as well as written
_READS_DEST = ("add", "sub", "and", "or", "xor", "shl", "shr", "sar", "inc", "dec", "neg", "imul", "adc", "sbb")
_NO_DEST = ("cmp", "test", "vucomisd", "vcomisd", "vucomiss", "vtestpd", "vptest")
_WRITES_FLAGS = _READS_DEST + _NO_DEST + ("div",)
_ZERO_IDIOMS = ("vxorpd", "vxorps", "vpxor", "vpcmpeqd", "vpcmpeqq", "vsubpd", "vpsubq", "xor", "sub")


def _register(token: str) -> str | None:
    m = re.fullmatch(r"[xyz]mm(\d+)", token)
    return f"v{m.group(1)}" if m else _GPR.get(token)


def operands(ins: str) -> tuple[list[str], list[str], list[str]]:
    """`(registers read, registers written, registers of an address)` of an
    Intel-syntax instruction; "flags" stands for the flags register."""
    op, _, rest = ins.partition(" ")
    ops = [o.strip() for o in re.split(r",(?![^\[]*\])", rest)] if rest else []
    reads: list[str] = []
    writes: list[str] = []
    address: list[str] = []
    for k, o in enumerate(ops):
        if "[" in o:
            inner = re.search(r"\[(.*)\]", o).group(1)
            address += [r for r in map(_register, re.findall(r"[a-z][a-z0-9]*", inner)) if r]
            continue
        r = _register(o)
        if r is None:
            continue
        if k == 0 and op not in _NO_DEST:
            writes.append(r)
            if op in _READS_DEST or op.startswith(("vfmadd", "vfmsub", "vfnmadd", "vfnmsub", "cmov")):
                reads.append(r)
        else:
            reads.append(r)
    if op.startswith(("cmov", "set", "adc", "sbb")):
        reads.append("flags")
    if op == "div":
        reads += ["a", "d"]
        writes += ["a", "d"]
    if op in _WRITES_FLAGS:
        writes.append("flags")
    registers = [o for o in ops if "[" not in o]
    if op in _ZERO_IDIOMS and len(registers) >= 2 and len(set(registers[-2:])) == 1 and len(registers) == len(ops):
        reads = []  # x ^ x, x - x, x == x: no input
    return reads, writes, address


# load-to-use cycles that llvm-mca's latency of an operation with a memory
# operand includes (Zen 3: 7 into vector registers, 4 into general ones); the
# operation's register inputs need not wait for the load
_LOAD_USE = {"vector": 7, "general": 4}


def critical_path(
    lines: list[str],
    latencies: list[int],
    accesses: list[list[tuple[str, int, int]]],
    iterations: int = 4,
    unforwarded: Collection[int] = (),
) -> tuple[float, float, list[tuple[int, float]]]:
    """The longest chain of dependencies through a step run back to back with
    itself: `(cycles it grows by a step, when one step's stretch of it starts,
    [(instruction, when it is done)] along that stretch, which ends with the
    last step's last result)`. Every instruction waits for its inputs only
    (unlimited resources) and takes its modelled latency; a load waits for the
    latest stores to the bytes it reads (`accesses`, from the trace), which
    llvm-mca leaves out. An operation that loads one of its operands counts the
    load's part of its latency from the address and the stored bytes only: its
    register operands join it after the load. A load in `unforwarded` takes its
    bytes when the stores of them have retired: when every instruction up to
    each of those stores is done."""
    ready: dict[object, float] = {}
    # when every instruction up to this one is done (retirement is in order)
    retired: dict[tuple[int, int], float] = {}
    latest = 0.0
    by: dict[object, tuple[int, int]] = {}
    done: dict[tuple[int, int], float] = {}
    before: dict[tuple[int, int], tuple[int, int] | None] = {}
    parsed = [operands(ins) for ins in lines]
    for it in range(iterations):
        for i, ((reads, writes, address), latency) in enumerate(zip(parsed, latencies)):
            loaded = [b for kind, a, n in accesses[i] if kind in "LM" for b in range(a, a + n)]
            stored = [b for kind, a, n in accesses[i] if kind in "SM" for b in range(a, a + n)]
            # the register operands' latency: all of it, or what follows the load
            after_load = latency
            if loaded and reads:
                kind = "vector" if any(r.startswith("v") for r in (*reads, *writes)) else "general"
                after_load = max(1, latency - _LOAD_USE[kind])
            finish, source = 0.0, None
            for names, cost in ((address, latency), (loaded, latency), (reads, after_load)):
                for name in names:
                    if name in ready and ready[name] + cost > finish:
                        finish, source = ready[name] + cost, by[name]
            if i in unforwarded:
                for b in loaded:
                    if b in by and retired[by[b]] + latency > finish:
                        finish, source = retired[by[b]] + latency, by[b]
            me = (it, i)
            done[me] = max(finish, float(latency))
            before[me] = source
            latest = max(latest, done[me])
            retired[me] = latest
            for name in (*writes, *stored):
                ready[name], by[name] = done[me], me
    ends = [max(t for (k, _), t in done.items() if k == it) for it in range(iterations)]
    growth = ends[-1] - ends[-2]
    node = max((t, me) for me, t in done.items() if me[0] == iterations - 1)[1]
    # back along the chain from the step's last result, one step's worth of it
    end = done[node]
    path = []
    while node is not None and end - done[node] < growth:
        path.append((node[1], done[node]))
        node = before[node]
    path.reverse()
    return growth, done[node] if node is not None else 0.0, path


# instructions back that a store may still be in the store buffer: a store
# leaves it soon after it retires, and Zen 3's reorder buffer holds 256
# operations (its store queue 64 stores; a single run's step stores once in
# about nine instructions)
FORWARD_WINDOW = 200


def unforwarded_loads(
    accesses: list[list[tuple[str, int, int]]], window: int = FORWARD_WINDOW
) -> dict[int, list[tuple[int, int]]]:
    """The loads of a step, run back to back with itself, whose bytes the store
    buffer cannot forward: bytes of a store at most `window` instructions back,
    but not all of the load's bytes from that one store (two stores, or a store
    and older memory). By position in the step: the stores it reads, `(position,
    size)`, a position below 0 being one in the step before."""
    n = len(accesses)
    last: dict[int, tuple[int, int, int]] = {}  # byte -> (instruction, store number, size)
    found: dict[int, list[tuple[int, int]]] = {}
    stores = 0
    for g in range(2 * n):
        i = g % n
        for kind, a, size in accesses[i]:
            if kind in "LM" and g >= n:
                recent = [last.get(b) for b in range(a, a + size)]
                recent = [r if r is not None and g - r[0] <= window else None for r in recent]
                sources = {r for r in recent if r is not None}
                if sources and (len(sources) > 1 or None in recent):
                    found[i] = sorted((r[0] - n, r[2]) for r in sources)
            if kind in "SM":
                stores += 1
                for b in range(a, a + size):
                    last[b] = (g, stores, size)
    return found


def round_trips(
    path: list[tuple[int, float]], start: float, accesses: list[list[tuple[str, int, int]]]
) -> tuple[int, float]:
    """`(how many, cycles)` of the chain's round trips through memory: a store
    followed on the chain by a load of what it stored, the cycles from the
    store's input to the load's result (what keeping the value in a register
    could save, but for a move)."""
    count, cycles = 0, 0.0
    for k in range(1, len(path)):
        (j, _), (i, t) = path[k - 1], path[k]
        if any(kind in "SM" for kind, _, _ in accesses[j]) and any(kind in "LM" for kind, _, _ in accesses[i]):
            count += 1
            cycles += t - (path[k - 2][1] if k >= 2 else start)
    return count, cycles


def latencies(report: str, count: int) -> list[int]:
    """Each instruction's latency from llvm-mca's instruction info view."""
    m = re.search(r"^\[1\]\s+\[2\].*Instructions:\n", report, re.M)
    if not m:
        raise ToolError("llvm-mca's report has no instruction info (run it with -instruction-info=true)")
    rows = report[m.end() :].splitlines()[:count]
    if len(rows) < count:
        raise ToolError(f"llvm-mca's instruction info has {len(rows)} rows, not {count}")
    return [int(row.split()[1]) for row in rows]


def summary(report: str) -> dict[str, float]:
    """Cycles per iteration, the throughput bound and the bottleneck shares of an
    llvm-mca report."""

    def grab(pattern: str) -> float:
        m = re.search(pattern, report)
        if not m:
            raise ToolError(f"llvm-mca's report has no match for {pattern!r}")
        return float(m.group(1))

    iterations = grab(r"Iterations:\s+(\d+)")
    out = {
        "cycles": grab(r"Total Cycles:\s+(\d+)") / iterations,
        "instructions": grab(r"Instructions:\s+(\d+)") / iterations,
        "bound": grab(r"Block RThroughput:\s+([\d.]+)"),
    }
    for key, pattern in (
        ("resource pressure", r"Resource Pressure\s+\[\s*([\d.]+)%"),
        ("register dependencies", r"Register Dependencies\s+\[\s*([\d.]+)%"),
        ("memory dependencies", r"Memory Dependencies\s+\[\s*([\d.]+)%"),
    ):
        m = re.search(pattern, report)
        out[key] = float(m.group(1)) if m else 0.0
    return out


def busiest(report: str) -> tuple[str, float, collections.Counter[str]]:
    """`(resource, cycles a step on each of its units, its cycles by mnemonic)`
    from an llvm-mca report of one iteration with the resource pressure view.
    A mnemonic with a memory operand is counted apart (`vaddsd mem`)."""
    names = re.findall(r"^\[([\d.]+)\]\s+-\s+(\S+)$", report, re.M)
    if not names:
        raise ToolError("llvm-mca's report has no resource table (run it with -resource-pressure)")
    columns = [column for column, _ in names]
    unit_name = [name for _, name in names]
    m = re.search(r"Resource pressure per iteration:\n.*\n(.*)\n", report)
    if not m:
        raise ToolError("llvm-mca's report has no resource pressure per iteration")
    per_iteration = [0.0 if v == "-" else float(v) for v in m.group(1).split()]
    units: dict[str, list[int]] = collections.defaultdict(list)
    for i, name in enumerate(unit_name):
        units[name].append(i)
    load = {name: sum(per_iteration[i] for i in idx) / len(idx) for name, idx in units.items()}
    top = max(load, key=load.get)
    by_mnemonic: collections.Counter[str] = collections.Counter()
    body = report.split("Resource pressure by instruction:", 1)
    for line in body[1].splitlines()[2:] if len(body) == 2 else []:
        fields = line.split()
        if len(fields) <= len(columns):
            continue
        try:
            values = [0.0 if v == "-" else float(v) for v in fields[: len(columns)]]
        except ValueError:
            continue
        ins = " ".join(fields[len(columns) :])
        key = ins.split(" ", 1)[0] + (" mem" if " ptr " in f" {ins} " else "")
        by_mnemonic[key] += sum(values[i] for i in units[top])
    return top, load[top], by_mnemonic


def model(binary: Path, args: list[str], steps: int, mcpu: str, iterations: int, warmup: int) -> dict:
    """Trace one step of `binary` and model it: llvm-mca's summary and busiest
    resource, and the longest dependency chain by part."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        costs, _ = instructions.run_callgrind(binary, args)
        candidates = sorted(a for a, n in costs.items() if n == steps)
        chains = instructions.inline_chains(binary, candidates) if candidates else {}
        if candidates and not any(instructions.has_line(c[0][1]) for c in chains.values() if c):
            raise ToolError(f"{binary} has no line tables; build it with CARGO_PROFILE_RELEASE_DEBUG=line-tables-only")
        mark = once_per_step(costs, chains, steps)
        text = instructions.disassembly(binary)
        # lackey writes every instruction and memory access: read its log from
        # a pipe and stop the program once the step is in hand
        read_end, write_end = os.pipe()
        lackey = subprocess.Popen(
            ["valgrind", "--tool=lackey", "--trace-mem=yes", f"--log-fd={write_end}", str(binary), *args],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=(write_end,),
        )
        os.close(write_end)
        try:
            with os.fdopen(read_end) as log:
                pcs, accesses = lackey_step(log, mark, lambda pc: pc in text, warmup)
        finally:
            lackey.kill()
            lackey.wait()
        asm = tmp / "step.s"
        lines, kept = step_assembly(pcs, text)
        asm.write_text("\n".join(lines) + "\n")

        def mca(*extra: str) -> str:
            info = [] if "-instruction-info=true" in extra else ["-instruction-info=false"]
            r = subprocess.run(
                ["llvm-mca", f"-mcpu={mcpu}", "-timeline=false", *info, *extra, str(asm)],
                capture_output=True,
                text=True,
            )
            if r.returncode != 0:
                raise ToolError(f"llvm-mca failed on the step of {binary}:\n{r.stderr[-2000:]}")
            return r.stdout

        result = summary(mca(f"-iterations={iterations}", "-bottleneck-analysis", "-resource-pressure=false"))
        result["executed"] = len(pcs)
        result["busiest"] = busiest(mca("-iterations=1", "-resource-pressure=true"))
        body = lines[1:]
        info = mca("-iterations=1", "-resource-pressure=false", "-instruction-info=true")
        memory = [accesses[k] for k in kept]
        lat = latencies(info, len(body))
        growth, previous, path = critical_path(body, lat, memory)
        result["round trips"] = round_trips(path, previous, memory)
        spans = unforwarded_loads(memory)
        result["chain unforwarded"] = critical_path(body, lat, memory, unforwarded=spans)[0]
        parts = instructions.inline_chains(binary, sorted({pcs[k] for k in kept}))

        def where(i: int) -> tuple[str, str]:
            """The innermost function and the part of instruction `i` of `body`."""
            frames = [instructions.short(f) for f, _ in parts.get(pcs[kept[i]], instructions.UNKNOWN)]
            return frames[0], next((f for f in frames if f in instructions.PARTS), "(outside the parts)")

        along: collections.Counter[str] = collections.Counter()
        result["path"] = []
        for i, t in path:
            inner, part = where(i)
            along[part] += t - previous
            previous = t
            result["path"].append((t, body[i], inner, part))
        result["chain"] = (growth, along)
        result["unforwarded"] = [(body[i], *where(i), sources) for i, sources in sorted(spans.items())]
    return result


def report(binary: Path, r: dict, top: int, path: bool = False, forwarding: bool = False) -> list[str]:
    resource, cycles, by_mnemonic = r["busiest"]
    lines = [
        f"{binary}: {r['executed']:,} instructions a step ({r['instructions']:,.0f} modelled, branches left out)",
        f"  {r['cycles']:,.0f} cycles a step in the model; throughput bound {r['bound']:,.0f} cycles",
        f"  cycles held back by register dependencies {r['register dependencies']:.1f} %,"
        f" by resource pressure {r['resource pressure']:.1f} %",
        f"  busiest resource {resource}: {cycles:,.0f} cycles a step on each of its units;"
        " its cycles by instruction (all units):",
    ]
    for name, n in by_mnemonic.most_common(top):
        lines.append(f"    {n:8.1f}  {name}")
    growth, along = r["chain"]
    lines.append(
        f"  longest dependency chain: {growth:,.0f} cycles a step (through registers and memory,"
        " unlimited resources); its cycles by part:"
    )
    for name, n in along.most_common(top):
        lines.append(f"    {n:8.0f}  {name}")
    trips, cycles = r["round trips"]
    lines.append(f"  on it, {trips} round trips through memory (a store, then a load of it): {cycles:,.0f} cycles")
    spans = r["unforwarded"]
    lines.append(
        f"  {len(spans)} loads a step read bytes of more than one recent store, which the store buffer cannot"
        " forward; by part:"
    )
    for name, n in collections.Counter(part for _, _, part, _ in spans).most_common(top):
        lines.append(f"    {n:8d}  {name}")
    lines.append(
        f"  the longest chain with each of them waiting until its stores retire: {r['chain unforwarded']:,.0f}"
        " cycles a step"
    )
    if forwarding:
        lines.append("  those loads (innermost function, part; the stores read: position in the step, bytes):")
        for ins, inner, part, sources in spans:
            stores = ", ".join(f"{k} ({size})" for k, size in sources)
            lines.append(f"    {ins:56s} {inner} ({part}); {stores}")
    if path:
        lines.append("  the chain, instruction by instruction (cycle it is done, innermost function, part):")
        lines += [f"    {t:8.0f}  {ins:56s} {inner} ({part})" for t, ins, inner, part in r["path"]]
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=1000, help="RK4 steps the program's arguments run (1 1: 1000)")
    ap.add_argument("--mcpu", default="native", help="the CPU llvm-mca models (native, znver3, skylake-avx512, …)")
    ap.add_argument("--iterations", type=int, default=20, help="steps llvm-mca runs back to back")
    ap.add_argument("--warmup", type=int, default=50, help="steps to let pass before the one recorded")
    ap.add_argument("--top", type=int, default=12, help="instructions to list for the busiest resource")
    ap.add_argument("--path", action="store_true", help="print the longest chain instruction by instruction")
    ap.add_argument("--forwarding", action="store_true", help="list the loads the store buffer cannot forward")
    ap.add_argument("--against", type=Path, metavar="BINARY", help="a second build, modelled beside the first")
    ap.add_argument("binary", type=Path)
    ap.add_argument("args", nargs=argparse.REMAINDER, help="the program's arguments (default: 1 1)")
    a = ap.parse_args(argv)
    args = a.args or ["1", "1"]
    for program in (a.binary, a.against):
        if program is not None and not program.is_file():
            print(f"error: no program at {program}", file=sys.stderr)
            return 2
    for tool in ("llvm-mca", "valgrind", "addr2line", "objdump"):
        if shutil.which(tool) is None:
            print(f"error: `{tool}` is not on the PATH (Debian: apt install llvm valgrind binutils)", file=sys.stderr)
            return 2
    try:
        for program in filter(None, (a.binary, a.against)):
            r = model(program, args, a.steps, a.mcpu, a.iterations, a.warmup)
            print("\n".join(report(program, r, a.top, a.path, a.forwarding)))
    except ToolError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.status
    return 0


if __name__ == "__main__":
    sys.exit(main())
