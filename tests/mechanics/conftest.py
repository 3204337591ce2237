"""Fixtures of the mechanics tests."""

import pytest


@pytest.fixture
def mg() -> float:
    """Body weight of the default 80 kg body, N."""
    return 80.0 * 9.81
