"""The shared state store: registered maps and airspace intents, outliving any one process.

Two implementations of one :class:`StateStore` protocol, chosen by the settings:
:class:`SQLiteStore` (embedded, a file under ``SKYROUTE_STATE_DIR`` shared by every worker
process of one machine) and :class:`RedisStore` (``SKYROUTE_REDIS_URL``, shared by replicas on
many machines). A state file that cannot be opened gives an :class:`UnavailableStore`, which
refuses every call with the reason.
"""

import logging
from pathlib import Path

from service.store.base import (
    RETAINED_CHANGES,
    ConflictCheck,
    IntentChange,
    IntentExtent,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    MultiConflictCheck,
    StateStore,
    StoreUnavailableError,
    TooManyIntentsError,
)
from service.store.redis_store import RedisStore
from service.store.sqlite_store import SQLiteStore
from service.store.unavailable import UnavailableStore

_log = logging.getLogger("skyroute.store")


def open_store(state_dir: Path, redis_url: str | None) -> StateStore:
    """Redis when a URL is given, else the embedded SQLite file under ``state_dir``.

    Never raises: a state file that cannot be opened is logged and gives an
    :class:`UnavailableStore` that says why on every call (the service starts without a store).
    """
    if redis_url:
        return RedisStore(redis_url)
    path = state_dir / "state.sqlite3"
    try:
        return SQLiteStore(path)
    except StoreUnavailableError as error:
        _log.error("no state store: %s (%s)", error, path)
        return UnavailableStore(str(error))


__all__ = [
    "RETAINED_CHANGES",
    "ConflictCheck",
    "IntentChange",
    "IntentExtent",
    "IntentRecord",
    "IntentUpdate",
    "MapClaim",
    "MultiConflictCheck",
    "RedisStore",
    "SQLiteStore",
    "StateStore",
    "StoreUnavailableError",
    "TooManyIntentsError",
    "UnavailableStore",
    "open_store",
]
