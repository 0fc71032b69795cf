"""The embedded store: one SQLite file (WAL mode) that every worker process of a machine shares.

Each process keeps one connection behind a lock; across processes SQLite's own locking
serialises writers, and an accept runs inside ``BEGIN IMMEDIATE`` (the write lock is taken
before the active intents are read), so the check and the insert are one atomic step. An
intent's extent (box and departure) and owner are columns beside its document, so an accept
reads only the rows whose extent overlaps the candidate's; a file of an older version gains
them when opened (:mod:`service.store.sqlite_schema`).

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
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import cast

from service.store.base import (
    ConflictCheck,
    IntentChange,
    IntentRecord,
    IntentUpdate,
    MapClaim,
    MultiConflictCheck,
    StoreUnavailableError,
    TooManyIntentsError,
)
from service.store.sqlite_file import FileIdentity, opening, set_aside_leftovers
from service.store.sqlite_schema import check_shape, upgrade

__all__ = ["SQLiteStore"]

_log = logging.getLogger("skyroute.store")
_BUSY_TIMEOUT_MS = 10_000
_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS maps (map_id TEXT PRIMARY KEY, document BLOB NOT NULL)",
    "CREATE TABLE IF NOT EXISTS intents ("
    " map_id TEXT NOT NULL, intent_id TEXT NOT NULL, expires_at_s REAL NOT NULL,"
    " document BLOB NOT NULL, PRIMARY KEY (map_id, intent_id))",
    "CREATE INDEX IF NOT EXISTS intents_by_expiry ON intents (map_id, expires_at_s)",
)
_NEIGHBOURS = (
    "SELECT intent_id, expires_at_s, document FROM intents"
    " WHERE map_id = ? AND expires_at_s > ?"
    " AND (min_x IS NULL OR (min_x <= ? AND max_x >= ? AND min_y <= ? AND max_y >= ?"
    " AND starts_at_s <= ? AND expires_at_s >= ?))"
    " ORDER BY intent_id"
)
_NOT_A_DATABASE = {"SQLITE_NOTADB", "SQLITE_CORRUPT"}


def _record(intent_id: object, expires_at_s: object, document: object) -> IntentRecord:
    """A row as a record, whatever a hand-written row holds (the reader checks the document).

    >>> record = _record("a", "soon", "text, not a blob")
    >>> record.intent_id, record.expires_at_s, record.document
    ('a', nan, b'text, not a blob')
    """
    if isinstance(document, bytes):
        blob = document
    else:
        blob = str(document).encode("utf-8", "surrogateescape")
    expires = float(expires_at_s) if isinstance(expires_at_s, int | float) else math.nan
    return IntentRecord(str(intent_id), expires, blob)


def _connect(path: Path) -> sqlite3.Connection:
    """A connection to the file, its schema checked (nothing written first), then made."""
    db = sqlite3.connect(
        path, timeout=_BUSY_TIMEOUT_MS / 1e3, isolation_level=None, check_same_thread=False
    )
    try:
        db.execute(f"PRAGMA busy_timeout = {_BUSY_TIMEOUT_MS}")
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
    >>> store.claim_map("m", b"{}", MapClaim("ops", 0.0, max_maps=1))
    True
    >>> store.get_map("m"), store.get_map("other")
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

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        with self._using() as db:
            rows = db.execute("SELECT document FROM maps WHERE map_id = ?", (map_id,)).fetchall()
        return bytes(cast(bytes, rows[0][0])) if rows else None

    def claim_map(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Count the tenant's claims and add this one under the write lock."""
        with self._writing() as db:
            mine = db.execute(
                "SELECT 1 FROM map_claims WHERE tenant = ? AND map_id = ?", (claim.tenant, map_id)
            ).fetchall()
            if not mine:
                (count,) = db.execute(
                    "SELECT COUNT(*) FROM map_claims WHERE tenant = ?", (claim.tenant,)
                ).fetchone()
                if count >= claim.max_maps:
                    return False
                db.execute("INSERT INTO map_claims VALUES (?, ?)", (claim.tenant, map_id))
            db.execute(
                "INSERT INTO maps (map_id, document, last_used_s) VALUES (?, ?, ?)"
                " ON CONFLICT (map_id) DO UPDATE SET last_used_s = excluded.last_used_s",
                (map_id, document, claim.now_s),
            )
        return True

    def touch_map(self, map_id: str, now_s: float) -> bool:
        """Set the map's last use; whether it is kept."""
        with self._writing() as db:
            cursor = db.execute(
                "UPDATE maps SET last_used_s = max(coalesce(last_used_s, ?), ?) WHERE map_id = ?",
                (now_s, now_s, map_id),
            )
        return cursor.rowcount > 0

    def expire_maps(self, used_before_s: float, now_s: float) -> list[str]:
        """Delete idle maps without active intents, their claims and intents, in one step."""
        with self._writing() as db:
            rows = db.execute(
                "SELECT map_id FROM maps WHERE last_used_s < ? AND map_id NOT IN"
                " (SELECT map_id FROM intents WHERE expires_at_s > ?)",
                (used_before_s, now_s),
            ).fetchall()
            idle = [(str(row[0]),) for row in rows]
            for table in ("maps", "map_claims", "intents"):
                db.executemany(f"DELETE FROM {table} WHERE map_id = ?", idle)
        return [map_id for (map_id,) in idle]

    def accept_intent(
        self,
        map_id: str,
        candidate: IntentRecord,
        conflict: ConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> IntentRecord | None:
        """Check and insert under the database's write lock (``BEGIN IMMEDIATE``)."""
        with self._writing() as db:
            db.execute(
                "DELETE FROM intents WHERE map_id = ? AND expires_at_s <= ?", (map_id, now_s)
            )
            self._check_owned(candidate, now_s, max_owned)
            found = conflict(self._neighbours(map_id, candidate, now_s))
            if found is None:
                self._insert(map_id, candidate)
        return found

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """Not yet."""
        raise NotImplementedError

    def update_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Not yet."""
        raise NotImplementedError

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """Not yet."""
        raise NotImplementedError

    def latest_change(self, map_id: str) -> int:
        """Not yet."""
        raise NotImplementedError

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        with self._using():
            return self._active(map_id, now_s)

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Delete an intent; whether it was there."""
        with self._using() as db:
            cursor = db.execute(
                "DELETE FROM intents WHERE map_id = ? AND intent_id = ?", (map_id, intent_id)
            )
        return IntentUpdate("updated" if cursor.rowcount > 0 else "missing")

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

    @contextmanager
    def _writing(self) -> Iterator[sqlite3.Connection]:
        """:meth:`_using` in a write transaction (``BEGIN IMMEDIATE``), rolled back on an error."""
        with self._using() as db:
            db.execute("BEGIN IMMEDIATE")
            try:
                yield db
            except BaseException:
                db.execute("ROLLBACK")
                raise
            db.execute("COMMIT")

    def _check_owned(self, candidate: IntentRecord, now_s: float, max_owned: int | None) -> None:
        if max_owned is None or candidate.owner is None:
            return
        (count,) = self._db.execute(
            "SELECT COUNT(*) FROM intents WHERE owner = ? AND expires_at_s > ?",
            (candidate.owner, now_s),
        ).fetchone()
        if count >= max_owned:
            raise TooManyIntentsError(
                f"tenant {candidate.owner!r} has {count} active intents, the most it may have",
                limit=max_owned,
            )

    def _insert(self, map_id: str, record: IntentRecord) -> None:
        box = record.extent
        extent = (
            (None,) * 5
            if box is None
            else (box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
        )
        self._db.execute(
            "INSERT INTO intents (map_id, intent_id, expires_at_s, document, min_x, min_y,"
            " max_x, max_y, starts_at_s, owner) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (map_id, record.intent_id, record.expires_at_s, record.document, *extent,
             record.owner),
        )  # fmt: skip

    def _neighbours(self, map_id: str, candidate: IntentRecord, now_s: float) -> list[IntentRecord]:
        """The active intents whose extent overlaps the candidate's (all if it has none)."""
        box = candidate.extent
        if box is None:
            return self._active(map_id, now_s)
        rows = self._db.execute(
            _NEIGHBOURS,
            (map_id, now_s, box.max_x, box.min_x, box.max_y, box.min_y,
             candidate.expires_at_s, box.starts_at_s),
        ).fetchall()  # fmt: skip
        return [_record(*row) for row in rows]

    def _active(self, map_id: str, now_s: float) -> list[IntentRecord]:
        rows = self._db.execute(
            "SELECT intent_id, expires_at_s, document FROM intents"
            " WHERE map_id = ? AND expires_at_s > ? ORDER BY intent_id",
            (map_id, now_s),
        ).fetchall()
        return [_record(*row) for row in rows]
