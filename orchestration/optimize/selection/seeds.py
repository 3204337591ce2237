"""The terrain seeds of each step after an optimization, kept apart so that no step sees another's terrains:
the final selection's (reselect), the validation's (validate), and the fresh held-out set (issue 13)."""

SELECTION_SEEDS = (101, 102, 103)
"""reselect: the top candidates walk these, the worst walk counts."""
VALIDATION_SEEDS = (11, 12, 13)
"""validate: the default test terrains, unseen by the optimization and the selection."""
FRESH_SEEDS = tuple(range(1001, 1021))
"""Issue 13: 20 fresh terrains no optimization, selection or earlier validation used (params/README.md)."""
