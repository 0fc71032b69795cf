"""The real app under test: fixtures that build it with chosen settings and wait until ready."""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import anyio.lowlevel
import pytest
from fastapi.testclient import TestClient

from service.app.clock import Clock
from service.app.settings import Settings
from service.main import create_app
from service.store import RedisStore, SQLiteStore, StateStore
from tests.service.intent_airspace import open_airspace

READY_TIMEOUT_S = 120.0  # a cold numba cache compiles every kernel first


def wait_ready(client: TestClient) -> None:
    deadline = time.monotonic() + READY_TIMEOUT_S
    while client.get("/readyz").status_code != 200:
        assert time.monotonic() < deadline, "the service never became ready"
        time.sleep(0.02)


class ManualClock:
    """Clocks that move only when told: ``advance``, or a paced stream's ``sleep`` (recorded)."""

    def __init__(self, unix_s: float = 1_800_000_000.0) -> None:
        self.unix = unix_s
        self.monotonic = 0.0
        self.sleeps: list[float] = []

    def advance(self, seconds: float) -> None:
        self.unix += seconds
        self.monotonic += seconds

    async def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.advance(seconds)
        await anyio.lowlevel.checkpoint()

    def clock(self) -> Clock:
        return Clock(unix_s=lambda: self.unix, monotonic_s=lambda: self.monotonic, sleep=self.sleep)


@contextmanager
def running(*, clock: Clock | None = None, **settings: Any) -> Iterator[TestClient]:
    """A ready client of a new app built with these settings (and clocks, if given)."""
    app = create_app(Settings(**settings), clock=clock)
    with TestClient(app, raise_server_exceptions=False) as client:
        wait_ready(client)
        yield client


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """A module's app, on a store of its own: what another module left there never meets it.

    (On the run's shared state folder, an intent another module had posted on the demo map
    refused the same intent here, whenever the two modules ran in one worker.)
    """
    with running(state_dir=tmp_path_factory.mktemp("module-state")) as ready:
        yield ready


@pytest.fixture
def make_client() -> Callable[..., Any]:
    return running


@pytest.fixture
def manual_clock() -> ManualClock:
    return ManualClock()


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


@dataclass(frozen=True)
class StoreSpec:
    """Where one fresh store lives (a SQLite file, or a prefix on a redis-server).

    Each :meth:`open` is another connection to it, as another process or replica would make.
    """

    kind: str
    path: Path | None = None
    url: str | None = None
    prefix: str = ""

    def open(self) -> StateStore:
        if self.kind == "sqlite":
            assert self.path is not None
            return SQLiteStore(self.path)
        assert self.url is not None
        return RedisStore(self.url, prefix=self.prefix)


StoreFactory = Callable[[], StateStore]


@pytest.fixture(params=["sqlite", "redis"])
def store_spec(request: pytest.FixtureRequest, tmp_path: Path) -> StoreSpec:
    """One fresh store of each kind: a file under the test's folder, or a new redis prefix."""
    if request.param == "sqlite":
        return StoreSpec("sqlite", path=tmp_path / "state" / "state.sqlite3")
    url = request.getfixturevalue("redis_url")
    return StoreSpec("redis", url=url, prefix=f"test-{uuid.uuid4().hex}:")


@pytest.fixture
def store_settings(store_spec: StoreSpec, tmp_path: Path) -> dict[str, Any]:
    """The app's settings for a store of each kind (redis: the session's server).

    The redis server is shared by every test of the session, so a test on it needs a map of its
    own (an obstacle of a fresh id) to begin with an empty airspace.
    """
    if store_spec.kind == "sqlite":
        return {"state_dir": tmp_path}
    return {"state_dir": tmp_path, "redis_url": store_spec.url}


@pytest.fixture
def new_store(store_spec: StoreSpec) -> Iterator[StoreFactory]:
    """Opens connections to one fresh store (several of them act like several processes)."""
    opened: list[StateStore] = []

    def make() -> StateStore:
        opened.append(store_spec.open())
        return opened[-1]

    yield make
    for store in opened:
        store.close()


@pytest.fixture
def empty_airspace(make_client, manual_clock, tmp_path):
    """A client on the manual clock, and a 200 m georeferenced map without obstacles.

    :mod:`tests.service.intent_airspace` has the bodies and the square its tests send.
    """
    with open_airspace(make_client, manual_clock, tmp_path) as opened:
        yield opened
