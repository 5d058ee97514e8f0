"""Fixtures shared across the test tree."""

from __future__ import annotations

from collections.abc import Iterator

import pytest


@pytest.fixture(scope="session")
def dask_scheduler() -> Iterator[str]:
    """The address of a local Dask cluster of 2 worker processes (1 thread each), started once
    for the tests that only run work on it; a test that kills or changes its workers starts a
    cluster of its own.

    Its workers stay up between the tests: each Dask test used to start 2 processes, import
    iapf in each and load its kernels, and stop them again.
    """
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        yield str(cluster.scheduler_address)
