"""Griffe extension: the docstrings' Sphinx roles become mkdocstrings cross-references.

devdraw's docstrings are Google style with Sphinx roles inline (:class:`MTRNNConfig`,
:meth:`~devdraw.MTRNN.fit`, :mod:`~.config`, :data:`SHAPES` …), which Markdown would print as
":class:" followed by code. This extension (loaded by the mkdocstrings Python handler, see
mkdocs.yml) rewrites each role, before the docstring is parsed, into an *optional* autorefs
reference: a link where the target is rendered on some page of the site, plain code where it is
not (optional references never warn). The target is resolved as Sphinx would: ``~`` shows the last
component only; a name is looked up in the object's own scope, then its parents' (class, module,
packages), then as an absolute path; a leading ``.`` is relative to the enclosing modules. The
source files are not changed.
"""

from __future__ import annotations

import html
import re
from typing import Any

from griffe import Alias, Extension, GriffeLoader, Module, Object

_ROLE = re.compile(r":(?:py:)?(?P<role>class|meth|func|mod|data|attr|exc|obj|const):`(?P<target>[^`]+)`")


def _canonical(loader: GriffeLoader, path: str) -> str | None:
    try:
        found = loader.modules_collection[path]
    except Exception:  # KeyError, ValueError, an alias that does not resolve
        return None
    if isinstance(found, Alias):
        try:
            return str(found.final_target.path)
        except Exception:
            return str(found.target_path)
    return str(found.path)


def _scopes(obj: Object | Alias) -> list[str]:
    """The object's own path (if it holds members) and its parents', innermost first."""
    out: list[str] = []
    node: Any = obj if (obj.is_class or obj.is_module) else obj.parent
    while node is not None:
        out.append(node.path)
        node = node.parent
    return out


def _resolve(loader: GriffeLoader, obj: Object | Alias, target: str) -> str | None:
    if target.startswith("."):
        node: Any = obj if obj.is_module else obj.module
        candidates = []
        while node is not None:
            candidates.append(node.path + target)
            node = node.parent
    else:
        candidates = [f"{scope}.{target}" for scope in _scopes(obj)] + [target]
    for candidate in candidates:
        found = _canonical(loader, candidate)
        if found is not None:
            return found
    return None


class SphinxRoles(Extension):
    """Rewrites Sphinx roles in every docstring of the loaded package (see the module docstring)."""

    def on_package(self, *, pkg: Module, loader: GriffeLoader, **kwargs: Any) -> None:
        seen: set[int] = set()
        stack: list[Object] = [pkg]
        while stack:
            obj = stack.pop()
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            if obj.docstring is not None:
                self._rewrite(loader, obj)
            stack.extend(m for m in obj.members.values() if not isinstance(m, Alias))

    @staticmethod
    def _rewrite(loader: GriffeLoader, obj: Object) -> None:
        docstring = obj.docstring
        assert docstring is not None

        def replace(m: re.Match[str]) -> str:
            raw = m.group("target").strip()
            short = raw.startswith("~")
            target = raw.lstrip("~").removesuffix("()")
            shown = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
            identifier = _resolve(loader, obj, target) or target.lstrip(".")
            return (
                f'<autoref identifier="{html.escape(identifier, quote=True)}" optional>'
                f"<code>{html.escape(shown)}</code></autoref>"
            )

        new = _ROLE.sub(replace, docstring.value)
        if new != docstring.value:
            docstring.value = new
            docstring.__dict__.pop("parsed", None)  # parsed lazily; drop a cached parse if there is one
