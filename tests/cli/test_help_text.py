"""Every command's and option's help survives rich's markup as written.

typer renders help through rich, which takes ``[word]`` as a style tag and drops it: the
help of ``case import`` printed "the wall friction ()" and "to put in ." for ``[well]`` and
``[well.survey]``, and ``record estimate --case`` "whose []" for ``[[sections]]``. Reference:
rich's own markup parser (rich.text.Text.from_markup) must give back the text with only the
escapes (``\\[``) removed.
"""

import click
import pytest
import typer.main

from stickslip.cli.app import app

rich_text = pytest.importorskip("rich.text")


def _helps(command: click.Command, path: str):
    if command.help:
        yield path, command.help
    for param in command.params:
        if getattr(param, "help", None):
            yield f"{path} {param.opts[0]}", param.help
    for name, sub in getattr(command, "commands", {}).items():
        yield from _helps(sub, f"{path} {name}")


def test_no_help_text_is_eaten_as_markup():
    texts = list(_helps(typer.main.get_command(app), "stickslip"))
    assert len(texts) > 100  # every command and option was walked
    eaten = [
        (where, text) for where, text in texts if rich_text.Text.from_markup(text).plain != text.replace("\\[", "[")
    ]
    assert not eaten, eaten
