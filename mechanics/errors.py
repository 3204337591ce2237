"""Errors raised by the mechanics."""


class MechanicsError(RuntimeError):
    """A mechanics step failed in the solver; the message carries exudyn's own error text."""
