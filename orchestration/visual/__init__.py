"""Seeing a run: the walker as a video (animate) and as an interactive HTML page (view)."""
