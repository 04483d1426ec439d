"""The ``ftsc`` command's entry point, outside the ``ftsc`` package.

``import ftsc`` loads numpy and the compiled core, about 0.2 s in which a Ctrl-C
would end in a traceback (or in a panic of the core's module set-up), before
:func:`ftsc.cli.main` can catch it. This module holds such a Ctrl-C until the
import is done, then ends quietly with exit status 130, as the command does for
a Ctrl-C later on. It cannot live inside the package: importing ``ftsc.cli``
runs ``ftsc/__init__.py`` first (so ``python -m ftsc``, which imports the
package before anything of ours runs, keeps that window).
"""

from __future__ import annotations

import signal
import sys


def main() -> int:
    """``ftsc``: :func:`ftsc.cli.main`, with a Ctrl-C during its import held."""
    held: list[int] = []
    # an ignored SIGINT (a background job) stays ignored; only Python's own
    # handler, which would raise inside the import, is replaced
    hold = signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if hold:
        signal.signal(signal.SIGINT, lambda signum, frame: held.append(signum))
    try:
        from ftsc.cli import main as run
    finally:
        if hold:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    if held:
        print("ftsc: interrupted", file=sys.stderr)
        return 130
    return run()
