"""``{cli-reference}``: the ``mo-lcs`` command's reference, rendered from its argument parser.

Every subcommand gets a section with its help line and its full ``--help`` text, so the reference is
the parser itself and cannot drift from it.
"""

from __future__ import annotations

import argparse

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective


class CliReference(SphinxDirective):
    has_content = False

    def run(self) -> list[nodes.Node]:
        from mo_lcs_envs.benchmark.cli import _parser

        parser = _parser()
        parser.prog = "mo-lcs"
        out: list[nodes.Node] = [nodes.literal_block(text=parser.format_help(), language="text")]
        actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        for action in actions:
            helps = {choice.dest: choice.help for choice in action._choices_actions}
            for name, sub in action.choices.items():
                sub.prog = f"mo-lcs {name}"
                section = nodes.section(ids=[f"mo-lcs-{name}"])
                section += nodes.title(text=f"mo-lcs {name}")
                if helps.get(name):
                    section += nodes.paragraph(text=helps[name])
                section += nodes.literal_block(text=sub.format_help(), language="text")
                out.append(section)
        return out


def setup(app: Sphinx) -> dict[str, bool]:
    app.add_directive("cli-reference", CliReference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
