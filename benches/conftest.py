"""Benchmarks: `python -m pytest benches` (after `pip install '.[bench]'`)."""

import os
import sys
from pathlib import Path

# numba's OpenMP threads otherwise spin after each `prange` region and steal the
# cores from whatever is timed next; passive waiting does not slow numba's own
# (seconds-long) parallel regions
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

sys.path.insert(0, str(Path(__file__).parent))
