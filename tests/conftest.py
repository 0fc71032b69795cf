"""Shared fixtures: the benchmark data folder (skips when absent) and a real redis-server."""

from collections.abc import Iterator
from pathlib import Path

import pytest

from bench.datasets import data_root
from bench.redis_server import redis_available, start_redis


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
