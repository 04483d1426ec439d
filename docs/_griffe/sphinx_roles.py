"""A griffe extension for the API reference: the docstrings' Sphinx roles
(``:class:`ftsc.Plant```, ``:func:`simulate```, ``:meth:`reset```, ``:data:``, ``:mod:``,
``:attr:``) become mkdocstrings cross-references when their target is a documented
object of a page of the site, and code spans otherwise.

The docstrings keep their roles because they are read in ``help()`` and IDEs too,
where Sphinx's spelling is the convention. mkdocs.yml loads this file
(``extensions:`` of the python handler); it is not a page (``exclude_docs``).
"""

from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:class|func|meth|data|mod|attr|obj|exc|const):`~?\.?([^`<>]+?)`")

#: The modules the API pages render (``::: module`` in docs/api/*.md): a target
#: elsewhere has no anchor, so it stays a code span.
RENDERED = {
    "ftsc.scenario",
    "ftsc.simulation",
    "ftsc.result",
    "ftsc.montecarlo",
    "ftsc.montecarlo_result",
    "ftsc.distributions",
    "ftsc.controller",
    "ftsc.plant",
    "ftsc.recorder",
    "ftsc.metrics",
    "ftsc.table",
    "ftsc.labels",
    "ftsc.plot",
    "ftsc.report",
    "ftsc.theory",
    "ftsc.integrations.rotorpy",
    "ftsc.gym",
    "ftsc.errors",
    "ftsc.schema",
    "ftsc.evaluate",
    "ftsc.tune",
}


def _lookup(pkg: griffe.Module, scope: griffe.Object, target: str) -> griffe.Object | griffe.Alias | None:
    """The object `target` names, seen from `scope` (its members, then its parents'),
    or as a full path from the package."""
    if target.startswith(pkg.name + "."):
        obj: Any = pkg
        try:
            for part in target.split(".")[1:]:
                obj = obj.members[part]
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
        return obj
    here: Any = scope
    while here is not None:
        first, _, rest = target.partition(".")
        try:
            obj = here.members.get(first)
            for part in rest.split(".") if rest else []:
                obj = obj.members[part] if obj is not None else None
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            obj = None
        if obj is not None:
            return obj
        here = here.parent
    return None


def _anchor(obj: Any) -> str | None:
    """The canonical path of `obj` if a page renders it, else None."""
    try:
        target = obj.final_target if obj.is_alias else obj
        path = target.canonical_path
        module = target.module.path if not target.is_module else target.path
        documented = target.is_module or bool(target.docstring)
    except (griffe.AliasResolutionError, griffe.CyclicAliasError, AttributeError):
        return None
    if module not in RENDERED or not documented:
        return None
    if any(part.startswith("_") for part in path.split(".")):
        return None
    return path


class SphinxRoles(griffe.Extension):
    """Rewrites the roles of every docstring of the package once it is loaded."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        seen: set[int] = set()
        stack: list[Any] = [pkg]
        while stack:
            obj = stack.pop()
            if id(obj) in seen or obj.is_alias:
                continue
            seen.add(id(obj))
            if obj.docstring is not None:
                scope = obj if (obj.is_class or obj.is_module) else obj.parent

                def repl(m: re.Match[str], scope: Any = scope) -> str:
                    target = m.group(1).strip()
                    found = _lookup(pkg, scope, target)
                    path = _anchor(found) if found is not None else None
                    return f"[`{target}`][{path}]" if path else f"`{target}`"

                obj.docstring.value = ROLE.sub(repl, obj.docstring.value)
            stack.extend(m for m in obj.members.values() if not m.is_alias)
