"""Shared fixtures: the benchmark data folder (skips when absent), a real redis-server, the app
in this process (``inprocess``, ``sky_client``). uvicorn on 127.0.0.1 (``server``) is in
tests/e2e/conftest.py, the one place that starts it."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from bench.common.datasets import data_root
from bench.common.redis_server import redis_available, start_redis
from clients import SkyrouteClient
from clients.cli.inprocess import InProcessService

# Every app this test run builds, and every uvicorn it starts (they inherit the environment),
# keeps its embedded state in this run's own folder: never in the machine-wide default, where
# other runs and servers would share (and race for) one SQLite file.
_STATE_DIR = tempfile.TemporaryDirectory(prefix="skyroute-test-state-")
os.environ["SKYROUTE_STATE_DIR"] = _STATE_DIR.name


@pytest.fixture(scope="session")
def bench_data() -> Path:
    root = data_root()
    if root is None:
        pytest.skip(
            "benchmark data not found: put the shared data at ../shared/benchmarks "
            "or set SKYROUTE_BENCH_DATA"
        )
    return root


@pytest.fixture(scope="session")
def redis_url() -> Iterator[str]:
    """A real redis-server on a free loopback port, for the whole session."""
    missing = redis_available()
    if missing is not None:
        pytest.skip(missing)
    with start_redis() as url:
        yield url


@pytest.fixture(scope="session")
def inprocess() -> Iterator[InProcessService]:
    with InProcessService(api_keys="") as running:
        running.wait_ready()
        yield running


@pytest.fixture
def sky_client(inprocess: InProcessService) -> Iterator[SkyrouteClient]:
    with inprocess.client() as ready:
        yield ready


@pytest.fixture
def tower_map() -> dict[str, Any]:
    """100 m x 100 m, one 20 m tower in the middle, georeferenced in Hamburg."""
    return {
        "bounds": [0, 0, 100, 100],
        "obstacles": [{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
        "origin": {"lon": 9.9937, "lat": 53.5511},
    }


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load) every numba kernel once, before any test, outside any deadline.

    On a cold numba cache (a fresh clone) compiling takes minutes on a loaded machine; done
    here first, it fills the cache that every uvicorn the tests start then loads in seconds,
    so no server's warm-up runs into the fixtures' wait for ``/readyz``.
    """
    import planner

    planner.warm_up()
