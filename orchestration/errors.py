"""Errors that are the user's to fix: the CLI prints them as one line and exits with status 2."""


class UserError(Exception):
    """A mistake in a file or an argument the user gave; the message says what and where."""


class ScenarioError(UserError):
    """A scenario file is missing, malformed or holds a value that is not allowed."""


class ParamsError(UserError):
    """A parameter file names an unknown parameter or holds a value out of its range."""
