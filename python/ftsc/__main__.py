"""``python -m ftsc``: the same as the ``ftsc`` command (:mod:`ftsc.cli`)."""

import sys

from .cli import main

sys.exit(main())
