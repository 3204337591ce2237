"""Every command's --help starts with one line that says what it does and ends with an example (issue 29 d)."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest

from reflexwalk.cli import COMMAND_HELP, build_parser, main


def _commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found.append((*path, name))
                found += _commands(sub, (*path, name))
    return found


COMMANDS = _commands(build_parser())


def test_the_walk_finds_every_command() -> None:
    assert {("walk",), ("init",), ("report",), ("cpg", "grid"), ("cpg", "fdbmin"), ("robustness",)} <= set(COMMANDS)


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_help_has_a_description_line_and_an_example(command: tuple[str, ...]) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as exit_:
        main([*command, "--help"])
    assert exit_.value.code == 0
    blocks = out.getvalue().split("\n\n")
    assert blocks[0].startswith(f"usage: reflexwalk {' '.join(command)}")
    description = blocks[1]
    assert "\n" not in description and description.endswith("."), f"not one line: {description!r}"
    assert not description[0].islower() and len(description) <= 120, description
    examples = out.getvalue().rpartition("\nexample")[2]
    assert examples.startswith(("s:\n", ":\n")), "no 'example:' section at the end"
    assert f"  reflexwalk {' '.join(command)}" in examples, examples


def test_the_command_list_says_what_each_command_help_says() -> None:
    """`reflexwalk --help` lists each command in the words of its own description line."""
    listing = " ".join(build_parser().format_help().split())
    for name, (line, _) in COMMAND_HELP.items():
        words = line.rstrip(".")
        words = words[0].lower() + words[1:] if words[1:2].islower() else words
        assert f"{name} {words}" in listing, name


def test_every_command_has_its_help_line() -> None:
    assert sorted(c[0] for c in COMMANDS if len(c) == 1) == sorted(COMMAND_HELP)


def test_a_command_imports_only_its_own_module() -> None:
    """`reflexwalk run` does not pay for importing the optimizer, the 3FBL studies or the exporter (start-up)."""
    import subprocess
    import sys

    code = ("import sys; from reflexwalk.cli import build_parser; build_parser('run').parse_args(['run', 'x']); "
            "print(' '.join(m for m in ('reflexwalk.optimize.cli', 'reflexwalk.cpg.cli', 'reflexwalk.export.cli', "
            "'reflexwalk.compare.command', 'reflexwalk.reproduce.cli', 'matplotlib.pyplot') if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert loaded == []
