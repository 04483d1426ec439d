"""The layout of the Rust core (docs/architecture.md): no import cycle between its
modules, test code included, and the folders layered as documented."""

from __future__ import annotations

import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "rust" / "ftsc-core" / "src"

#: The folders from the bottom up: a folder may use those before it, never after.
#: (`error` names a partial run, so it sits on `simulation::run`, which needs only
#: `numerics`: see test_errors_need_only_the_run.)
LAYERS = ("numerics", "scenario", "model", "inputs", "control", "simulation", "stepping", "batch", "schema")


def _module_of(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return "::".join(parts)


def _strip_comments(text: str) -> str:
    text = re.sub(r'r#"(?:.|\n)*?"#', '""', text)  # raw strings (JSON in tests)
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)  # strings: their braces are not code
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def _strip_test_items(text: str) -> str:
    """The code without the items marked `#[cfg(test)]` (test modules, helpers)."""
    while (at := text.find("#[cfg(test)]")) >= 0:
        semi, brace = text.find(";", at), text.find("{", at)
        if semi >= 0 and (brace < 0 or semi < brace):
            end = semi + 1
        else:
            depth, end = 0, brace
            while True:
                depth += {"{": 1, "}": -1}.get(text[end], 0)
                end += 1
                if depth == 0:
                    break
        text = text[:at] + text[end:]
    return text


def _uses(text: str) -> set[str]:
    """Every `crate::a::b::…` path the code names, `use` groups expanded."""
    out = set()
    groups = r"crate::((?:[a-z_][a-z0-9_]*::)*)\{([^}]*)\}"
    for group in re.finditer(groups, text):
        for item in group.group(2).split(","):
            item = item.strip()
            if item == "self":
                out.add(group.group(1).rstrip(":"))
            elif item:
                out.add(group.group(1) + item.split("::")[0])
    for path in re.finditer(r"crate((?:::[A-Za-z_][A-Za-z0-9_]*)+)", re.sub(groups, "", text)):
        out.add(path.group(1)[2:])
    return out


def _graph() -> dict[str, set[str]]:
    """Module → the modules its code uses. Test modules (`#[cfg(test)]`) are
    children that nothing uses, so they cannot close a cycle and are left out."""
    files = {_module_of(p): p for p in SRC.rglob("*.rs")}
    modules = set(files)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in files.items():
        if mod.endswith("::tests"):
            continue
        text = _strip_test_items(_strip_comments(path.read_text(encoding="utf-8")))
        for used in _uses(text):
            parts = used.split("::")
            # the deepest module the path names
            target = next(
                ("::".join(parts[:k]) for k in range(len(parts), 0, -1) if "::".join(parts[:k]) in modules), None
            )
            if target is not None and target != mod and not mod.startswith(target + "::"):
                graph[mod].add(target)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_checker_sees_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
    assert _uses("use crate::x::{y, z::W};\nlet v = crate::p::q::r();") == {"x::y", "x::z", "p::q::r"}
    code = 'use crate::a;\n#[cfg(test)]\nuse crate::b;\n#[cfg(test)]\nmod tests {\n fn f() { let s = "}"; { crate::c::d(); } }\n}\nfn g() {}'
    assert _uses(_strip_test_items(_strip_comments(code))) == {"a"}


def test_no_import_cycle_between_core_modules():
    graph = _graph()
    assert len(graph) > 30, sorted(graph)
    assert _cycle(graph) is None, " → ".join(_cycle(graph) or [])


def test_errors_need_only_the_run():
    graph = _graph()
    assert graph["error"] <= {"simulation::run"}, graph["error"]
    assert graph["simulation::run"] <= {"simulation::metrics", "numerics::lanes"}, graph["simulation::run"]
    assert graph["simulation::metrics"] <= {"numerics::lanes"}, graph["simulation::metrics"]


def test_folders_are_layered():
    rank = {name: k for k, name in enumerate(LAYERS)}
    bad = []
    for mod, targets in _graph().items():
        top = mod.split("::")[0]
        if top not in rank:
            continue
        for t in targets:
            other = t.split("::")[0]
            if other in rank and rank[other] > rank[top]:
                bad.append(f"{mod} uses {t}")
    assert not bad, bad


def test_the_contract_lives_in_the_repository():
    # the semantics are docs/semantics.md's; nothing shipped or documented may point
    # to a specification outside the repository (an installed package has none)
    root = SRC.parents[2]
    outside = re.compile(r"SPEC\.md|SPEC §|shared/SPEC|\.\./shared/")
    paths = [*root.glob("*.md"), *root.glob("docs/**/*.md"), *root.glob("python/**/*.py")]
    paths += [*root.glob("rust/**/*.rs"), *root.glob("notebooks/*.ipynb"), *root.glob("examples/*.py")]
    assert len(paths) > 100
    found = [str(p.relative_to(root)) for p in paths if outside.search(p.read_text(encoding="utf-8"))]
    assert not found, found
    assert (root / "docs" / "semantics.md").stat().st_size > 10_000
