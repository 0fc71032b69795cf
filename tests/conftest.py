"""Shared fixtures of tests/ (the root conftest.py has those of every folder).

A real redis-server, the app in this process (``inprocess``, ``sky_client``). uvicorn on
127.0.0.1 (``server``) is in tests/e2e/conftest.py, the one place that starts it.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from bench.common.redis_server import redis_available, start_redis
from clients import SkyrouteClient
from clients.cli.inprocess import InProcessService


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
