"""The real app under test: fixtures that build it with chosen settings and wait until ready."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import pytest
from fastapi.testclient import TestClient

from service.app.settings import Settings
from service.main import create_app

READY_TIMEOUT_S = 120.0  # a cold numba cache compiles every kernel first


def wait_ready(client: TestClient) -> None:
    deadline = time.monotonic() + READY_TIMEOUT_S
    while client.get("/readyz").status_code != 200:
        assert time.monotonic() < deadline, "the service never became ready"
        time.sleep(0.02)


@contextmanager
def running(**settings: Any) -> Iterator[TestClient]:
    """A ready client of a new app built with these settings."""
    app = create_app(Settings(**settings))
    with TestClient(app, raise_server_exceptions=False) as client:
        wait_ready(client)
        yield client


@pytest.fixture(scope="module")
def client() -> Iterator[TestClient]:
    with running() as ready:
        yield ready


@pytest.fixture
def make_client() -> Callable[..., Any]:
    return running


def _square_map(**extra: Any) -> dict[str, Any]:
    """100 m x 100 m, one 20 m tower in the middle."""
    return {
        "bounds": [0, 0, 100, 100],
        "resolution_m": 1.0,
        "obstacles": [{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
        **extra,
    }


@pytest.fixture
def square_map() -> Callable[..., dict[str, Any]]:
    return _square_map


@pytest.fixture
def courtyard_map() -> dict[str, Any]:
    """A 40 m block with an enclosed 20 m courtyard (a hole) in a 100 m square."""
    return {
        "bounds": [0, 0, 100, 100],
        "obstacles": [
            {
                "id": "block",
                "polygon": [[30, 30], [70, 30], [70, 70], [30, 70]],
                "holes": [[[40, 40], [60, 40], [60, 60], [40, 60]]],
            }
        ],
    }
