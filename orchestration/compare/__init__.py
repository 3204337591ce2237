"""Regression comparison of traces: csv-compare tube and gait-cycle comparison.

``reflexwalk compare BASE NEW`` is ``configure_parser``/``run`` (wired into the CLI by reflexwalk.cli);
``main(argv)`` runs it stand-alone. ``make_golden`` trims a trace for a committed reference.
"""

from reflexwalk.compare.command import compare_traces, configure_parser, main, run
from reflexwalk.compare.golden import make_golden

__all__ = ["compare_traces", "configure_parser", "main", "make_golden", "run"]
