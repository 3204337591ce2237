"""Gait analysis: touchdown/takeoff events, cycle normalisation, summary metrics and human norms."""
