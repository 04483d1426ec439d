"""The documentation site's structure (mkdocs.yml, docs/, docs/api/): every page is
reached from the navigation, every navigation entry exists, and the API reference
covers the public modules. CI builds the site itself (``mkdocs build --strict`` in
.ci/run), which also checks every link and anchor; these checks need no MkDocs and
say which page is missing."""

from __future__ import annotations

import ast
import importlib.util
import re
from pathlib import Path
from typing import Any

import pytest

yaml = pytest.importorskip("yaml")

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CONFIG = ROOT / "mkdocs.yml"
# the folder of the API reference's griffe extension: not a page (exclude_docs)
NOT_PAGES = ("_griffe",)
# tables that scripts write next to their figures: pages, but not_in_nav
GENERATED = "figures/"
DIRECTIVE = re.compile(r"^:::\s+([\w.]+)\s*$", re.MULTILINE)


class _Loader(yaml.SafeLoader):
    """mkdocs.yml's ``!!python/…`` tags (the toc's slugify function) read as None."""


_Loader.add_multi_constructor("tag:yaml.org,2002:python/", lambda loader, suffix, node: None)


def _config() -> dict[str, Any]:
    return yaml.load(CONFIG.read_text(encoding="utf-8"), Loader=_Loader)


def _nav_pages(entries: Any) -> list[str]:
    pages: list[str] = []
    for entry in entries:
        if isinstance(entry, str):
            pages.append(entry)
        elif isinstance(entry, dict):
            for value in entry.values():
                pages += _nav_pages(value) if isinstance(value, list) else [value]
    return pages


def _doc_pages() -> set[str]:
    return {
        p.relative_to(DOCS).as_posix()
        for p in DOCS.rglob("*.md")
        if not any(part in NOT_PAGES for part in p.relative_to(DOCS).parts)
    }


def test_every_page_is_in_the_nav():
    config = _config()
    nav = set(_nav_pages(config["nav"]))
    missing = sorted(p for p in _doc_pages() - nav if not p.startswith(GENERATED))
    assert not missing, f"docs pages not in mkdocs.yml's nav: {missing}"
    assert f"/{GENERATED}" in config["not_in_nav"].split()


def test_every_nav_entry_exists():
    nav = _nav_pages(_config()["nav"])
    absent = [p for p in nav if not (DOCS / p).is_file()]
    assert not absent, f"mkdocs.yml's nav names pages that do not exist: {absent}"
    repeated = sorted({p for p in nav if nav.count(p) > 1})
    assert not repeated, f"pages in the nav twice: {repeated}"


def _directives() -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for page in sorted((DOCS / "api").glob("*.md")):
        for module in DIRECTIVE.findall(page.read_text(encoding="utf-8")):
            out.setdefault(module, []).append(page.name)
    return out


def test_api_directives_name_modules_that_exist():
    for module, pages in _directives().items():
        assert importlib.util.find_spec(module) is not None, f"{pages}: ::: {module} is not a module"


def test_api_reference_covers_the_public_modules():
    # every public module of the package has a page, except the CLI (documented by
    # `ftsc --help` and the README) and the package's own entry point
    package = ROOT / "python" / "ftsc"
    public = {"ftsc"}
    for p in package.rglob("*.py"):
        rel = p.relative_to(package).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(part.startswith("_") for part in parts):
            continue
        public.add(".".join(["ftsc", *parts]))
    # modules whose names are re-exported by a package page (ftsc.gym shows
    # ftsc.gym.env's classes), and the CLI
    covered_elsewhere = {"ftsc.cli", "ftsc.gym.env", "ftsc.integrations"}
    missing = sorted(public - set(_directives()) - covered_elsewhere)
    assert not missing, f"public modules without an API page (docs/api/*.md): {missing}"


def _extension_rendered() -> set[str]:
    """``RENDERED`` of docs/_griffe/sphinx_roles.py, read from its source: importing
    the extension needs griffe (the docs extra's), which the test command does not
    install, and a skipped check would never run in CI."""
    tree = ast.parse((DOCS / "_griffe" / "sphinx_roles.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "RENDERED" for t in node.targets):
            return set(ast.literal_eval(node.value))
    raise AssertionError("docs/_griffe/sphinx_roles.py defines no RENDERED")


def test_rendered_modules_are_known_to_the_cross_reference_extension():
    # docs/_griffe/sphinx_roles.py links a role only to modules a page renders
    rendered = set(_directives()) - {"ftsc"}
    known = _extension_rendered()
    assert rendered <= known, sorted(rendered - known)


def test_ci_builds_the_site_strictly():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert re.search(r"mkdocs build --strict\b", ci)
    assert _config().get("strict") is True
    gitignore = (ROOT / ".gitignore").read_text(encoding="utf-8").split()
    assert "/site" in gitignore or "site/" in gitignore


def _public_modules() -> list[str]:
    import pkgutil

    import ftsc

    names = ["ftsc"] + [f"ftsc.{m.name}" for m in pkgutil.iter_modules(ftsc.__path__) if not m.name.startswith("_")]
    return [*names, "ftsc.gym.env", "ftsc.integrations.rotorpy"]


@pytest.mark.parametrize("name", _public_modules())
def test_docstring_examples_hold(name: str):
    # the Examples sections the API reference shows are run as doctests: their
    # outputs are worked out by hand (2 ln 2, a trapezoid, a settling time), so
    # they check the code as well as the docs
    import doctest
    import importlib

    try:
        module = importlib.import_module(name)
    except ImportError as e:
        # only an optional dependency may be missing (the test extra has them all);
        # a broken import of ftsc's own fails
        if e.name is None or e.name.split(".")[0] == "ftsc":
            raise
        pytest.skip(f"{name}: {e}")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, report=False)
    assert result.failed == 0, (
        f"{name}: {result.failed} of {result.attempted} docstring examples fail (python -m doctest)"
    )
