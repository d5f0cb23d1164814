"""MkDocs hook: the docstrings' Sphinx roles (:class:`Mesh`, :func:`~shapekit.load`) read as code
in the API pages, which mkdocstrings renders as Markdown."""

from __future__ import annotations

import re

from markdown import Extension
from markdown.preprocessors import Preprocessor
from mkdocs.plugins import event_priority

ROLE = re.compile(r":(?:py:)?(?:class|func|meth|attr|mod|data|exc|obj):`~?([^`]+)`")


class _Roles(Preprocessor):
    def run(self, lines: list[str]) -> list[str]:
        return [ROLE.sub(r"`\1`", line) for line in lines]


class SphinxRoles(Extension):
    def extendMarkdown(self, md):
        md.preprocessors.register(_Roles(md), "shapekit_sphinx_roles", 40)


@event_priority(100)  # before mkdocstrings copies the Markdown extensions for the docstrings
def on_config(config):
    config.markdown_extensions.append(SphinxRoles())
    return config
