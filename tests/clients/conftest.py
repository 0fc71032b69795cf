"""The real app in this process (clients.cli.inprocess), ready, for the client's tests."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from clients import SkyrouteClient
from clients.cli.inprocess import InProcessService


@pytest.fixture(scope="session")
def service() -> Iterator[InProcessService]:
    with InProcessService(api_keys="") as running:
        running.wait_ready()
        yield running


@pytest.fixture
def client(service: InProcessService) -> Iterator[SkyrouteClient]:
    with service.client() as ready:
        yield ready


@pytest.fixture
def square_map() -> dict[str, Any]:
    """100 m x 100 m, one 20 m tower in the middle, georeferenced in Hamburg."""
    return {
        "bounds": [0, 0, 100, 100],
        "obstacles": [{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
        "origin": {"lon": 9.9937, "lat": 53.5511},
    }
