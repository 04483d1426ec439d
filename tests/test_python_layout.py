"""The layout of the Python front: no import cycle between ftsc's modules (lazy
imports inside functions included), and no module but ``ftsc.schema`` spelling
again what the core exports (channel, control, metric, status and plant-override
names, the settling band, the divergence limit, the record row count)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import ftsc
from ftsc import schema

PACKAGE = Path(ftsc.__file__).resolve().parent
MODULES = sorted(PACKAGE.glob("*.py"))


def _name(path: Path) -> str:
    return "ftsc" if path.stem == "__init__" else f"ftsc.{path.stem}"


def _imports(path: Path, known: set[str]) -> set[str]:
    """The ftsc modules `path` imports anywhere in its body, inside functions too.

    ``from .x import y`` and ``from . import x`` (with ``x`` a module) import
    ``ftsc.x``; ``from . import y`` of a name that is not a module (``__version__``)
    imports the package ``ftsc`` itself, i.e. runs its ``__init__``. (Importing a
    submodule also initialises its package first, but that needs only the names
    bound so far, so it is not an edge.)"""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "ftsc"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                assert node.level == 1, f"{path.name}: the package is flat; update this test for subpackages"
                base = f"ftsc.{node.module}" if node.module else "ftsc"
            elif node.module and node.module.split(".")[0] == "ftsc":
                base = node.module
            else:
                continue
            out |= {f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names}
    return (out & known) - {_name(path)}


def _graph() -> dict[str, set[str]]:
    known = {_name(p) for p in MODULES} | {"ftsc._core"}
    graph = {_name(p): _imports(p, known) for p in MODULES}
    graph["ftsc._core"] = set()  # the compiled core imports nothing of the front
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of `graph` as a path that starts and ends on the same node, or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_checker_sees_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_the_graph_sees_lazy_and_package_imports(tmp_path):
    lazy = tmp_path / "lazy.py"
    lazy.write_text("def f():\n    from .result import SimResult\n    from . import plot, __version__\n")
    known = {"ftsc", "ftsc.result", "ftsc.plot", "ftsc.lazy"}
    assert _imports(lazy, known) == {"ftsc.result", "ftsc.plot", "ftsc"}
    plain = tmp_path / "plain.py"
    plain.write_text("from . import plot\nimport ftsc.result\n")
    assert _imports(plain, known) == {"ftsc.plot", "ftsc.result"}


def test_no_import_cycle_between_the_modules():
    graph = _graph()
    assert {"ftsc", "ftsc.scenario", "ftsc.result", "ftsc.plot", "ftsc.theory", "ftsc.montecarlo"} <= set(graph)
    # the graph is not empty: the front is layered on the schema
    assert "ftsc.schema" in graph["ftsc.scenario"] and "ftsc.result" in graph["ftsc.theory"]
    cycle = _cycle(graph)
    assert cycle is None, " → ".join(cycle or [])


def _string_collections(tree: ast.AST) -> list[tuple[int, tuple[str, ...]]]:
    out = []
    for node in ast.walk(tree):
        strings = isinstance(node, (ast.Tuple, ast.List, ast.Set)) and node.elts
        if strings and all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
            out.append((node.lineno, tuple(e.value for e in node.elts)))
    return out


SPELLED = {
    "channels": set(schema.CHANNELS),
    "controls": set(schema.CONTROLS),
    "metrics": set(schema.METRICS),
    "statuses": set(schema.STATUS),
    "plant overrides": set(schema.PLANT_OVERRIDES),
}


@pytest.mark.parametrize("path", [p for p in MODULES if p.stem != "schema"], ids=lambda p: p.stem)
def test_no_module_spells_the_schema_again(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for line, strings in _string_collections(tree):
        for what, names in SPELLED.items():
            # three names of one of the core's lists, written by hand
            assert not (len(strings) >= 3 and set(strings) <= names), f"{path.name}:{line} spells {what}: {strings}"
    numbers = {
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, float) and not isinstance(node.value, bool)
    }
    assert schema.DIVERGENCE_LIMIT not in numbers, f"{path.name} spells the divergence limit"
    if path.stem != "plot":  # plot's literals are figure coordinates, not the band
        assert schema.SETTLING_BAND not in numbers, f"{path.name} spells the settling band"
    # the record row count is the core's (_core.record_rows), not a formula here
    assert not re.search(r"round\([^)]*duration", path.read_text(encoding="utf-8")), path.name


def test_the_spelling_check_sees_a_hand_written_tuple():
    tree = ast.parse('CH = ("x", "y", "z", "phi", "theta", "psi")\nok = ("a", "b")\n')
    found = [s for _, s in _string_collections(tree) if len(s) >= 3 and set(s) <= SPELLED["channels"]]
    assert found == [("x", "y", "z", "phi", "theta", "psi")]


def _stub_signatures() -> dict[str, list[tuple[str, str | None]]]:
    tree = ast.parse((PACKAGE / "_core.pyi").read_text(encoding="utf-8"))
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            args = node.args.args
            defaults = [None] * (len(args) - len(node.args.defaults)) + [ast.unparse(d) for d in node.args.defaults]
            out[node.name] = [(a.arg, d) for a, d in zip(args, defaults)]
    return out


def test_the_stubs_are_the_cores_functions():
    import inspect

    from ftsc import _core

    stubs = _stub_signatures()
    functions = {n for n in dir(_core) if not n.startswith("_") and callable(getattr(_core, n))}
    classes = {n for n in functions if isinstance(getattr(_core, n), type)}
    assert set(stubs) == functions - classes
    # the classes' methods are checked by mypy's stubtest in .ci/run
    stub_classes = {
        n.name
        for n in ast.parse((PACKAGE / "_core.pyi").read_text(encoding="utf-8")).body
        if isinstance(n, ast.ClassDef)
    }
    assert stub_classes == classes
    for name, params in stubs.items():
        sig = inspect.signature(getattr(_core, name))
        got = [(p.name, None if p.default is p.empty else repr(p.default)) for p in sig.parameters.values()]
        assert got == params, name
    assert "__version__: str" in (PACKAGE / "_core.pyi").read_text(encoding="utf-8")
