"""Adapters between ftsc and other tools' interfaces (issue #13).

Each adapter is a module of its own, imported by name, and the only place its
tool is imported: ``import ftsc`` and ``import ftsc.integrations`` import none
of them.

- :mod:`ftsc.integrations.rotorpy`: ftsc's controller in RotorPy's simulator and
  the map between RotorPy's vehicle parameters and ftsc's (docs/rotorpy.md).
"""

from __future__ import annotations

__all__: list[str] = []
