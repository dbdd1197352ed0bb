"""Griffe extension for the API pages (mkdocs.yml loads it into mkdocstrings): the Sphinx roles that
docstrings use for other objects (:func:`cdpr.solve`, :meth:`Robot.replace`, :mod:`cdpr.patterns`)
become cross-references, a link to the object's entry where the site has one and plain code where
it has none, so that no raw role reaches the site. The docstrings themselves keep their roles
(read as they are by help() and IDEs)."""

from __future__ import annotations

import re
from typing import Any, Iterator

import griffe

# :func:`name`, :meth:`~module.Class.name`, :py:class:`name`, with an optional "()" after the name
ROLE = re.compile(r":(?:py:)?(?:func|meth|class|attr|mod|data|obj|exc|const):`(~?)([\w.]+)(\(\))?`")


def _objects(obj: Any) -> Iterator[Any]:
    """``obj`` and every object defined inside it (aliases, documented where they are defined,
    left out)."""
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)


def _target(obj: Any, name: str) -> str:
    """The full path ``name`` stands for in ``obj``'s scope (its first part resolved among the
    object's and its parents' names and imports), or ``name`` itself when it resolves to none."""
    head, _, rest = name.partition(".")
    scope = obj
    while scope is not None:
        try:
            full = scope.resolve(head)
        except (griffe.NameResolutionError, AttributeError, KeyError):
            scope = scope.parent
            continue
        return f"{full}.{rest}" if rest else full
    return name


def _reference(obj: Any, match: re.Match) -> str:
    short, name, call = match.group(1), match.group(2), match.group(3) or ""
    shown = (name.rsplit(".", 1)[-1] if short else name) + call
    # optional: linked when the site documents the target, plain code (no warning) when not
    return f'<autoref identifier="{_target(obj, name)}" optional><code>{shown}</code></autoref>'


class SphinxRoles(griffe.Extension):
    """Rewrites the roles of every docstring in a package once the package is loaded."""

    def on_package(self, *, pkg: Any, **kwargs: Any) -> None:
        for obj in _objects(pkg):
            if obj.docstring is not None and ":" in obj.docstring.value:
                obj.docstring.value = ROLE.sub(lambda m, o=obj: _reference(o, m), obj.docstring.value)
