"""The embedded store: one SQLite file (WAL mode) that every worker process of a machine shares.

Each process keeps one connection behind a lock; across processes SQLite's own locking
serialises writers, and an accept, update or release runs inside ``BEGIN IMMEDIATE`` (the
write lock is taken before the active intents are read), so the check (conflicts, the ovn)
and the write, with its entry in the map's change log, are one atomic step
(:class:`~service.store.sqlite_intents.IntentRows`). An intent's extent (box and departure),
owner and ovn are columns beside its document, so an accept reads only the rows whose extent
overlaps the candidate's; a file of an older version gains them when opened
(:mod:`service.store.sqlite_schema`).

Every call first checks that the path still names the file the store opened
(:class:`~service.store.sqlite_file.FileIdentity`): a file removed or replaced while serving
would leave this worker on a database that the others (restarted on a new file) no longer
share, so the store then refuses with :class:`StoreUnavailableError` instead. A file that is not
a SQLite database, or holds tables of another shape, is refused when it is opened.
"""

from __future__ import annotations

import functools
import logging
import sqlite3
import threading
import time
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
)
from service.store.batches import SingleAccept, check_owner_bounds, check_same_id
from service.store.change_entries import Write
from service.store.snapshot_checks import first_refusal, refusal_since
from service.store.sqlite_connection import BUSY_TIMEOUT_MS, connect, open_failure
from service.store.sqlite_file import FileIdentity, WriteTurns, opening, set_aside_leftovers
from service.store.sqlite_intents import IntentRows

__all__ = ["SQLiteStore"]

_log = logging.getLogger("skyroute.store")


class SQLiteStore(SingleAccept):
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
                self._db = connect(path)
                self._identity = FileIdentity.of(path)
                self._turns = WriteTurns(path, BUSY_TIMEOUT_MS / 1e3)
        except (OSError, sqlite3.Error) as error:
            raise open_failure(path, error) from error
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
            for table in ("maps", "map_claims", "intents", "intent_changes"):
                db.executemany(f"DELETE FROM {table} WHERE map_id = ?", idle)
        return [map_id for (map_id,) in idle]

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """Check a snapshot outside the write lock, then what changed since, and insert them all.

        The check of the snapshot runs without any lock (:mod:`service.store.snapshot_checks`);
        under the write lock (``BEGIN IMMEDIATE``) only the changes logged since are checked.
        """
        with self._using() as db:
            rows = IntentRows(db)
            seen = rows.latest(map_id)
            nears = [rows.neighbours(map_id, candidate, now_s) for candidate in candidates]
        refused = first_refusal(candidates, nears, conflict)
        if refused is not None:
            return refused
        with self._writing() as db:
            rows = IntentRows(db)
            rows.drop_expired(map_id, now_s)
            check_owner_bounds(candidates, lambda owner: rows.count_owned(owner, now_s), max_owned)
            refused = self._since(rows, map_id, seen, candidates, conflict, now_s)
            if refused is not None:
                return refused
            for candidate in candidates:
                rows.insert(map_id, candidate)
            rows.log(map_id, [Write("created", candidate) for candidate in candidates], now_s)
        return None

    @staticmethod
    def _since(
        rows: IntentRows,
        map_id: str,
        seen: int,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
    ) -> tuple[int, IntentRecord] | None:
        """Under the write lock: the candidates against what changed after change ``seen``."""
        latest = rows.latest(map_id)
        if latest == seen:
            return None
        changes = rows.changes(map_id, seen, latest - seen)
        near = functools.partial(rows.neighbours, map_id, now_s=now_s)
        return refusal_since(candidates, changes, (seen, latest), near, conflict, now_s)

    def update_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Compare the ovn, check and replace the row under the write lock."""
        check_same_id(intent_id, candidate)
        with self._writing() as db:
            rows = IntentRows(db)
            rows.drop_expired(map_id, now_s)
            stored = rows.stored(map_id, intent_id, now_s)
            if stored is None:
                return IntentUpdate("missing")
            if stored.ovn != expected_ovn:
                return IntentUpdate("stale", stored)
            if conflict is not None:
                near = rows.neighbours(map_id, candidate, now_s)
                found = conflict([record for record in near if record.intent_id != intent_id])
                if found is not None:
                    return IntentUpdate("conflict", found)
            rows.delete(map_id, intent_id)
            rows.insert(map_id, candidate)
            rows.log(map_id, [Write("changed", candidate, stored)], now_s)
        return IntentUpdate("updated", candidate)

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Compare the ovn (when one is expected) and delete the row under the write lock."""
        with self._writing() as db:
            rows = IntentRows(db)
            stored = rows.stored(map_id, intent_id, now_s)
            if stored is None:
                return IntentUpdate("missing")
            if expected_ovn is not None and stored.ovn != expected_ovn:
                return IntentUpdate("stale", stored)
            rows.delete(map_id, intent_id)
            rows.log(map_id, [Write("deleted", stored)], time.time() if now_s is None else now_s)
        return IntentUpdate("updated", stored)

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """The logged changes after ``after_seq`` (one read: a consistent snapshot)."""
        with self._using() as db:
            return IntentRows(db).changes(map_id, after_seq, limit)

    def latest_change(self, map_id: str) -> int:
        """The map's latest change number."""
        with self._using() as db:
            return IntentRows(db).latest(map_id)

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``."""
        with self._using() as db:
            return IntentRows(db).active(map_id, now_s)

    def intents_near(self, map_id: str, near: IntentRecord, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s`` that ``near`` may meet."""
        with self._using() as db:
            return IntentRows(db).neighbours(map_id, near, now_s)

    def intent_by_id(self, map_id: str, intent_id: str, now_s: float) -> IntentRecord | None:
        """The map's intent of that id if it is not expired at ``now_s`` (one row)."""
        with self._using() as db:
            return IntentRows(db).stored(map_id, intent_id, now_s)

    def keep_suggestion(
        self, suggestion_id: str, document: bytes, expires_at_s: float, now_s: float
    ) -> None:
        """Write the row (replacing one of that id), dropping the expired ones."""
        with self._writing() as db:
            db.execute("DELETE FROM suggestions WHERE expires_at_s <= ?", (now_s,))
            db.execute(
                "INSERT OR REPLACE INTO suggestions VALUES (?, ?, ?)",
                (suggestion_id, document, expires_at_s),
            )

    def read_suggestion(self, suggestion_id: str, now_s: float) -> bytes | None:
        """The row's document unless it has expired."""
        with self._using() as db:
            rows = db.execute(
                "SELECT document FROM suggestions WHERE suggestion_id = ? AND expires_at_s > ?",
                (suggestion_id, now_s),
            ).fetchall()
        return bytes(cast(bytes, rows[0][0])) if rows else None

    def ping(self) -> None:
        """Raise when the path no longer names the store's file, or the file cannot be read."""
        with self._using() as db:
            db.execute("SELECT count(*) FROM sqlite_master").fetchall()

    def close(self) -> None:
        """Close the connection and the writers' lock file."""
        with self._lock:
            self._db.close()
            self._turns.close()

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
        """:meth:`_using` in a write transaction (``BEGIN IMMEDIATE``), rolled back on an error.

        Leaving the block early (``return``) commits what was written so far.
        """
        with self._using() as db, self._turns.turn():
            db.execute("BEGIN IMMEDIATE")
            try:
                yield db
            except BaseException:
                db.execute("ROLLBACK")
                raise
            db.execute("COMMIT")
