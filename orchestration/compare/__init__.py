"""Regression comparison of traces: csv-compare tube and gait-cycle comparison."""
