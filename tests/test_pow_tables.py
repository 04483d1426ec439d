"""The fractional power's tables in the Rust core are what their generator gives:
every entry recomputed in 60-digit decimal arithmetic, rounded once, independent of
any libm (``rust/ftsc-core/tools/gen_pow_tables.py``)."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import script_module

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "rust" / "ftsc-core" / "tools" / "gen_pow_tables.py"
TABLES = ROOT / "rust" / "ftsc-core" / "src" / "numerics" / "pow_tables.rs"


def _generator():
    return script_module.load(TOOL)


def test_committed_tables_are_the_generated_ones():
    assert TABLES.read_text() == _generator().main(), (
        "regenerate: python rust/ftsc-core/tools/gen_pow_tables.py > rust/ftsc-core/src/numerics/pow_tables.rs"
    )


def test_tables_satisfy_their_identities():
    gen = _generator()
    invc, logc = gen.ln_table()
    tail, sbits = gen.exp_table()
    for i in range(gen.N):
        lo = gen.bits_to_float(gen.OFF + (i << 45))
        hi = gen.bits_to_float(gen.OFF + ((i + 1) << 45))
        # z invc − 1 stays within the polynomial's range over the whole interval
        assert max(abs(lo * invc[i] - 1), abs(hi * invc[i] - 1)) < 0.0039
        assert math.isclose(logc[i], -math.log(invc[i]), rel_tol=1e-15, abs_tol=1e-17)
        # 2^(i/128) to 80 bits by an integer 128th root (no exp, no decimal)
        exact = Fraction(_iroot(2 ** (i + gen.N * 80), gen.N), 2**80)
        two = gen.bits_to_float(sbits[i] + (i << 45))
        assert abs(Fraction(two) - exact) <= Fraction(math.ulp(two)) / 2
        assert math.isclose(tail[i], float((exact - Fraction(two)) / Fraction(two)), rel_tol=1e-6, abs_tol=1e-22)


def _iroot(t: int, n: int) -> int:
    """floor(t^(1/n)) by bisection."""
    lo, hi = 1, 1 << (t.bit_length() // n + 1)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if mid**n <= t else (lo, mid)
    return lo
