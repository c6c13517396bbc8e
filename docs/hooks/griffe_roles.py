"""A griffe extension of the documentation site: the reStructuredText roles of mobopt's
docstrings (``:func:`x```, ``:class:`~a.b```, ``:math:`x```) as Markdown the API reference
renders (code spans and ``$x$`` math)."""

from __future__ import annotations

import re

import griffe

_REF = re.compile(r":(?:func|class|meth|attr|mod|data|obj|exc):`~?([^`]*)`")
_MATH = re.compile(r":math:`([^`]*)`")


class RstRoles(griffe.Extension):
    def on_object(self, *, obj, **kwargs) -> None:
        doc = obj.docstring
        if doc is not None:
            text = _REF.sub(lambda m: f"`{m.group(1)}`", doc.value)
            doc.value = _MATH.sub(lambda m: f"${m.group(1)}$", text)
