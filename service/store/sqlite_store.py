"""The embedded store: one SQLite file (WAL mode) that every worker process of a machine shares.

Each process keeps one connection behind a lock; across processes SQLite's own locking
serialises writers, and an accept runs inside ``BEGIN IMMEDIATE`` (the write lock is taken
before the active intents are read), so the check and the insert are one atomic step.

Every call first checks that the path still names the file the store opened
(:class:`~service.store.sqlite_file.FileIdentity`): a file removed or replaced while serving
would leave this worker on a database that the others (restarted on a new file) no longer
share, so the store then refuses with :class:`StoreUnavailableError` instead. A file that is not
a SQLite database, or holds tables of another shape, is refused when it is opened.
"""

from __future__ import annotations

import logging
import math
import sqlite3
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import cast

from service.store.base import ConflictCheck, IntentRecord, StoreUnavailableError
from service.store.sqlite_file import FileIdentity, opening, set_aside_leftovers

__all__ = ["SQLiteStore"]

_log = logging.getLogger("skyroute.store")
_BUSY_TIMEOUT_MS = 10_000
_COLUMNS = {
    "maps": ("map_id", "document"),
    "intents": ("map_id", "intent_id", "expires_at_s", "document"),
}
_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS maps (map_id TEXT PRIMARY KEY, document BLOB NOT NULL)",
    "CREATE TABLE IF NOT EXISTS intents ("
    " map_id TEXT NOT NULL, intent_id TEXT NOT NULL, expires_at_s REAL NOT NULL,"
    " document BLOB NOT NULL, PRIMARY KEY (map_id, intent_id))",
    "CREATE INDEX IF NOT EXISTS intents_by_expiry ON intents (map_id, expires_at_s)",
)
_NOT_A_DATABASE = {"SQLITE_NOTADB", "SQLITE_CORRUPT"}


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


def _check_schema(db: sqlite3.Connection, name: str) -> None:
    """Raise when a table of ours is there with other columns (another program's file)."""
    for table, expected in _COLUMNS.items():
        found = tuple(str(row[1]) for row in db.execute(f"PRAGMA table_info({table})"))
        if found and found != expected:
            raise StoreUnavailableError(
                f"the state file {name} holds a table {table} of another shape "
                f"(columns {', '.join(found)}; expected {', '.join(expected)}): "
                "move it away and start again"
            )


def _connect(path: Path) -> sqlite3.Connection:
    """A connection to the file, its schema checked (nothing written first), then made."""
    db = sqlite3.connect(
        path, timeout=_BUSY_TIMEOUT_MS / 1e3, isolation_level=None, check_same_thread=False
    )
    try:
        db.execute(f"PRAGMA busy_timeout = {_BUSY_TIMEOUT_MS}")
        _check_schema(db, path.name)
        db.execute("PRAGMA journal_mode = WAL")
        db.execute("PRAGMA synchronous = NORMAL")
        for statement in _SCHEMA:
            db.execute(statement)
    except BaseException:
        db.close()
        raise
    return db


def _open_failure(path: Path, error: OSError | sqlite3.Error) -> StoreUnavailableError:
    name = path.name
    if getattr(error, "sqlite_errorname", None) in _NOT_A_DATABASE:
        return StoreUnavailableError(
            f"the state file {name} is not a SQLite database ({error}): "
            "move it away and start again"
        )
    detail = error.strerror if isinstance(error, OSError) else str(error)
    return StoreUnavailableError(f"the state file {name} cannot be opened ({detail})")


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
            with opening(path):
                for leftover in set_aside_leftovers(path):
                    _log.warning("%s was left by a removed state file: set aside", leftover)
                self._db = _connect(path)
                self._identity = FileIdentity.of(path)
        except (OSError, sqlite3.Error) as error:
            raise _open_failure(path, error) from error
        self._lock = threading.Lock()

    def put_map(self, map_id: str, document: bytes) -> None:
        """Keep a map's canonical JSON (a second put of the same id changes nothing)."""
        with self._using() as db:
            db.execute("INSERT OR IGNORE INTO maps VALUES (?, ?)", (map_id, document))

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        with self._using() as db:
            rows = db.execute("SELECT document FROM maps WHERE map_id = ?", (map_id,)).fetchall()
        return bytes(cast(bytes, rows[0][0])) if rows else None

    def accept_intent(
        self, map_id: str, candidate: IntentRecord, conflict: ConflictCheck, now_s: float
    ) -> IntentRecord | None:
        """Check and insert under the database's write lock (``BEGIN IMMEDIATE``)."""
        with self._using() as db:
            db.execute("BEGIN IMMEDIATE")
            try:
                db.execute(
                    "DELETE FROM intents WHERE map_id = ? AND expires_at_s <= ?", (map_id, now_s)
                )
                found = conflict(self._active(map_id, now_s))
                if found is None:
                    db.execute(
                        "INSERT INTO intents VALUES (?, ?, ?, ?)",
                        (map_id, candidate.intent_id, candidate.expires_at_s, candidate.document),
                    )
            except BaseException:
                db.execute("ROLLBACK")
                raise
            db.execute("COMMIT")
        return found

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        with self._using():
            return self._active(map_id, now_s)

    def release_intent(self, map_id: str, intent_id: str) -> bool:
        """Delete an intent; whether it was there."""
        with self._using() as db:
            cursor = db.execute(
                "DELETE FROM intents WHERE map_id = ? AND intent_id = ?", (map_id, intent_id)
            )
        return cursor.rowcount > 0

    def ping(self) -> None:
        """Raise when the path no longer names the store's file, or the file cannot be read."""
        with self._using() as db:
            db.execute("SELECT count(*) FROM sqlite_master").fetchall()

    def close(self) -> None:
        """Close the connection."""
        with self._lock:
            self._db.close()

    @contextmanager
    def _using(self) -> Iterator[sqlite3.Connection]:
        """The connection, under the lock, once the path is seen to name the same file."""
        with self._lock:
            self._identity.check()
            try:
                yield self._db
            except sqlite3.Error as error:
                raise StoreUnavailableError("the state file cannot be read or written") from error

    def _active(self, map_id: str, now_s: float) -> list[IntentRecord]:
        rows = self._db.execute(
            "SELECT intent_id, expires_at_s, document FROM intents"
            " WHERE map_id = ? AND expires_at_s > ? ORDER BY intent_id",
            (map_id, now_s),
        ).fetchall()
        return [_record(*row) for row in rows]
