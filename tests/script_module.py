"""Import a script of the project (a tool, an example) by its path, for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path


def load(path: Path, name: str | None = None):
    """The module of the script at `path`, registered in `sys.modules` under
    `name` (its file's stem by default), so that dataclasses and pickling
    inside it find it."""
    name = name or path.stem
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
