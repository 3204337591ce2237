"""Errors that are the user's to fix: the CLI prints them as one line and exits with status 2."""

import sys
from collections.abc import Callable


class UserError(Exception):
    """A mistake in a file or an argument the user gave; the message says what and where."""


class ScenarioError(UserError):
    """A scenario file is missing, malformed or holds a value that is not allowed."""


class ParamsError(UserError):
    """A parameter file names an unknown parameter or holds a value out of its range."""


def exit_status(action: Callable[[], int]) -> int:
    """The status of a `python -m` module command's work: its own, or 2 after one line "error: ..." on stderr
    when it raised a UserError (as the `reflexwalk` command line does)."""
    try:
        return action()
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
