"""One connection to the state file: its pragmas, its tables made and upgraded, or why not.

:func:`connect` checks the file's tables before anything is written (a file of another
program's is refused), puts it in WAL mode and makes or upgrades the schema
(:mod:`service.store.sqlite_schema`); :func:`open_failure` says why a file cannot be opened,
as the :class:`StoreUnavailableError` the store raises.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

from service.store.base import StoreUnavailableError
from service.store.sqlite_schema import check_shape, upgrade

__all__ = ["BUSY_TIMEOUT_MS", "connect", "open_failure"]

BUSY_TIMEOUT_MS = 10_000
"""How long a connection waits for another's write lock before it fails, milliseconds."""
_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS maps (map_id TEXT PRIMARY KEY, document BLOB NOT NULL)",
    "CREATE TABLE IF NOT EXISTS intents ("
    " map_id TEXT NOT NULL, intent_id TEXT NOT NULL, expires_at_s REAL NOT NULL,"
    " document BLOB NOT NULL, PRIMARY KEY (map_id, intent_id))",
    "CREATE INDEX IF NOT EXISTS intents_by_expiry ON intents (map_id, expires_at_s)",
    "CREATE TABLE IF NOT EXISTS suggestions (suggestion_id TEXT PRIMARY KEY,"
    " document BLOB NOT NULL, expires_at_s REAL NOT NULL)",
)
_NOT_A_DATABASE = {"SQLITE_NOTADB", "SQLITE_CORRUPT"}


def connect(path: Path) -> sqlite3.Connection:
    """A connection to the file, its schema checked (nothing written first), then made."""
    db = sqlite3.connect(
        path, timeout=BUSY_TIMEOUT_MS / 1e3, isolation_level=None, check_same_thread=False
    )
    try:
        db.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
        check_shape(db, path.name)
        db.execute("PRAGMA journal_mode = WAL")
        db.execute("PRAGMA synchronous = NORMAL")
        for statement in _SCHEMA:
            db.execute(statement)
        upgrade(db)
    except BaseException:
        db.close()
        raise
    return db


def open_failure(path: Path, error: OSError | sqlite3.Error) -> StoreUnavailableError:
    """Why the file cannot be opened, naming the file (not its folder) and what to do."""
    name = path.name
    if getattr(error, "sqlite_errorname", None) in _NOT_A_DATABASE:
        return StoreUnavailableError(
            f"the state file {name} is not a SQLite database ({error}): "
            "move it away and start again"
        )
    detail = error.strerror if isinstance(error, OSError) else str(error)
    return StoreUnavailableError(f"the state file {name} cannot be opened ({detail})")
