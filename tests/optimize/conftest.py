"""Fixtures of the optimization tests: one embedded Dask cluster for the whole session."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


@pytest.fixture(scope="session")
def local_client() -> Iterator[Any]:
    """One embedded 2-worker LocalCluster for all tests that need it (starting one costs ~2 s)."""
    from reflexwalk.optimize.dask_pool import dask_client

    with dask_client(n_workers=2, worker_death_retries=0) as client:
        yield client
