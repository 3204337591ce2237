"""reflexwalk: reflex- and CPG-based human walking simulation (orchestration layer)."""

__version__ = "0.1.0"
