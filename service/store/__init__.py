"""The shared state store: registered maps and airspace intents, outliving any one process.

Two implementations of one :class:`StateStore` protocol, chosen by the settings:
:class:`SQLiteStore` (embedded, a file under ``SKYROUTE_STATE_DIR`` shared by every worker
process of one machine) and :class:`RedisStore` (``SKYROUTE_REDIS_URL``, shared by replicas on
many machines).
"""

from pathlib import Path

from service.store.base import (
    ConflictCheck,
    IntentExtent,
    IntentRecord,
    MapClaim,
    StateStore,
    StoreUnavailableError,
    TooManyIntentsError,
)
from service.store.redis_store import RedisStore
from service.store.sqlite_store import SQLiteStore


def open_store(state_dir: Path, redis_url: str | None) -> StateStore:
    """Redis when a URL is given, else the embedded SQLite file under ``state_dir``."""
    if redis_url:
        return RedisStore(redis_url)
    return SQLiteStore(state_dir / "state.sqlite3")


__all__ = [
    "ConflictCheck",
    "IntentExtent",
    "IntentRecord",
    "MapClaim",
    "RedisStore",
    "SQLiteStore",
    "StateStore",
    "StoreUnavailableError",
    "TooManyIntentsError",
    "open_store",
]
