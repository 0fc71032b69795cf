"""The embedded store: one SQLite file (WAL mode) that every worker process of a machine shares.

Each process keeps one connection behind a lock; across processes SQLite's own locking
serialises writers, and an accept runs inside ``BEGIN IMMEDIATE`` (the write lock is taken
before the active intents are read), so the check and the insert are one atomic step.
"""

from __future__ import annotations

import math
import sqlite3
import threading
from pathlib import Path
from typing import cast

from service.store.base import ConflictCheck, IntentRecord, StoreUnavailableError

__all__ = ["SQLiteStore"]

_BUSY_TIMEOUT_MS = 10_000
_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS maps (map_id TEXT PRIMARY KEY, document BLOB NOT NULL)",
    "CREATE TABLE IF NOT EXISTS intents ("
    " map_id TEXT NOT NULL, intent_id TEXT NOT NULL, expires_at_s REAL NOT NULL,"
    " document BLOB NOT NULL, PRIMARY KEY (map_id, intent_id))",
    "CREATE INDEX IF NOT EXISTS intents_by_expiry ON intents (map_id, expires_at_s)",
)


def _record(intent_id: object, expires_at_s: object, document: object) -> IntentRecord:
    """A row as a record, whatever a hand-written row holds (the reader checks the document).

    >>> _record("a", "soon", "text, not a blob")
    IntentRecord(intent_id='a', expires_at_s=nan, document=b'text, not a blob')
    """
    if isinstance(document, bytes):
        blob = document
    else:
        blob = str(document).encode("utf-8", "surrogateescape")
    expires = float(expires_at_s) if isinstance(expires_at_s, int | float) else math.nan
    return IntentRecord(str(intent_id), expires, blob)


class SQLiteStore:
    """A :class:`~service.store.StateStore` in one SQLite file.

    >>> import tempfile, pathlib
    >>> store = SQLiteStore(pathlib.Path(tempfile.mkdtemp()) / "state.sqlite3")
    >>> store.put_map("m", b"{}"); store.get_map("m"), store.get_map("other")
    (b'{}', None)
    >>> store.accept_intent("m", IntentRecord("a", 10.0, b"{}"), lambda active: None, 0.0)
    >>> [r.intent_id for r in store.active_intents("m", 5.0)], store.active_intents("m", 10.0)
    (['a'], [])
    >>> store.close()
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(
                path, timeout=_BUSY_TIMEOUT_MS / 1e3, isolation_level=None, check_same_thread=False
            )
            self._db.execute(f"PRAGMA busy_timeout = {_BUSY_TIMEOUT_MS}")
            self._db.execute("PRAGMA journal_mode = WAL")
            self._db.execute("PRAGMA synchronous = NORMAL")
            for statement in _SCHEMA:
                self._db.execute(statement)
        except (OSError, sqlite3.Error) as error:
            raise StoreUnavailableError("the state file cannot be opened") from error
        self._lock = threading.Lock()

    def put_map(self, map_id: str, document: bytes) -> None:
        """Keep a map's canonical JSON (a second put of the same id changes nothing)."""
        self._execute("INSERT OR IGNORE INTO maps VALUES (?, ?)", (map_id, document))

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        rows = self._execute("SELECT document FROM maps WHERE map_id = ?", (map_id,))
        return bytes(cast(bytes, rows[0][0])) if rows else None

    def accept_intent(
        self, map_id: str, candidate: IntentRecord, conflict: ConflictCheck, now_s: float
    ) -> IntentRecord | None:
        """Check and insert under the database's write lock (``BEGIN IMMEDIATE``)."""
        with self._lock:
            try:
                self._db.execute("BEGIN IMMEDIATE")
                try:
                    self._db.execute(
                        "DELETE FROM intents WHERE map_id = ? AND expires_at_s <= ?",
                        (map_id, now_s),
                    )
                    found = conflict(self._active(map_id, now_s))
                    if found is None:
                        self._db.execute(
                            "INSERT INTO intents VALUES (?, ?, ?, ?)",
                            (
                                map_id,
                                candidate.intent_id,
                                candidate.expires_at_s,
                                candidate.document,
                            ),
                        )
                except BaseException:
                    self._db.execute("ROLLBACK")
                    raise
                self._db.execute("COMMIT")
            except sqlite3.Error as error:
                raise StoreUnavailableError("the state file cannot be read or written") from error
        return found

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        with self._lock:
            try:
                return self._active(map_id, now_s)
            except sqlite3.Error as error:
                raise StoreUnavailableError("the state file cannot be read or written") from error

    def release_intent(self, map_id: str, intent_id: str) -> bool:
        """Delete an intent; whether it was there."""
        with self._lock:
            try:
                cursor = self._db.execute(
                    "DELETE FROM intents WHERE map_id = ? AND intent_id = ?", (map_id, intent_id)
                )
            except sqlite3.Error as error:
                raise StoreUnavailableError("the state file cannot be read or written") from error
        return cursor.rowcount > 0

    def ping(self) -> None:
        """Raise when the file cannot be read."""
        self._execute("SELECT 1", ())

    def close(self) -> None:
        """Close the connection."""
        with self._lock:
            self._db.close()

    def _active(self, map_id: str, now_s: float) -> list[IntentRecord]:
        rows = self._db.execute(
            "SELECT intent_id, expires_at_s, document FROM intents"
            " WHERE map_id = ? AND expires_at_s > ? ORDER BY intent_id",
            (map_id, now_s),
        ).fetchall()
        return [_record(*row) for row in rows]

    def _execute(self, sql: str, parameters: tuple[object, ...]) -> list[tuple[object, ...]]:
        with self._lock:
            try:
                return self._db.execute(sql, parameters).fetchall()
            except sqlite3.Error as error:
                raise StoreUnavailableError("the state file cannot be read or written") from error
