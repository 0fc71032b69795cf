"""The SQLite store's intent rows: read, written and logged inside the caller's transaction.

:class:`IntentRows` works on one connection that the store holds under its lock, within the
write transaction it opened (``BEGIN IMMEDIATE``), so what it reads is still so when it writes.
Every write of an intent is logged in ``intent_changes`` in that same transaction: the map's
next number is one past its latest (the write lock makes two writers take turns), and a map
keeps its latest :data:`~service.store.base.RETAINED_CHANGES` entries.
"""

from __future__ import annotations

import math
import sqlite3
from collections.abc import Sequence

from service.store.base import (
    RETAINED_CHANGES,
    IntentChange,
    IntentExtent,
    IntentRecord,
)
from service.store.change_entries import Write, decode_change, encode_change

__all__ = ["IntentRows", "record_of_row"]

_COLUMNS = "intent_id, expires_at_s, document, min_x, min_y, max_x, max_y, starts_at_s, owner, ovn"
_NEIGHBOURS = (  # the inner search reads only the index intents_by_extent
    f"SELECT {_COLUMNS} FROM intents WHERE rowid IN (SELECT rowid FROM intents"
    " WHERE map_id = ? AND expires_at_s > ?"
    " AND (min_x IS NULL OR (min_x <= ? AND max_x >= ? AND min_y <= ? AND max_y >= ?"
    " AND starts_at_s <= ? AND expires_at_s >= ?)))"
    " ORDER BY intent_id"
)


def _text(value: object) -> str | None:
    return None if value is None else str(value)


def record_of_row(
    intent_id: object, expires_at_s: object, document: object, *rest: object
) -> IntentRecord:
    """A row (:data:`_COLUMNS`) as a record, whatever a hand-written row holds.

    The reader checks the document; an extent with a value that is not a number is none.

    >>> record = record_of_row("a", "soon", "text, not a blob", 0, 0, "x", 1, 0, None, "v")
    >>> record.intent_id, record.expires_at_s, record.document, record.extent, record.ovn
    ('a', nan, b'text, not a blob', None, 'v')
    """
    if isinstance(document, bytes):
        blob = document
    else:
        blob = str(document).encode("utf-8", "surrogateescape")
    expires = float(expires_at_s) if isinstance(expires_at_s, int | float) else math.nan
    box = [float(v) for v in rest[:5] if isinstance(v, int | float)]
    owner, ovn = rest[5:6], rest[6:7]
    extent = IntentExtent(*box) if len(box) == 5 else None
    return IntentRecord(
        str(intent_id),
        expires,
        blob,
        extent,
        _text(owner[0]) if owner else None,
        _text(ovn[0]) if ovn else None,
    )


class IntentRows:
    """The intents and change log of the store's connection ``db``."""

    def __init__(self, db: sqlite3.Connection) -> None:
        self._db = db

    def drop_expired(self, map_id: str, now_s: float) -> None:
        """Delete the map's intents expired at ``now_s`` (they are not logged)."""
        self._db.execute(
            "DELETE FROM intents WHERE map_id = ? AND expires_at_s <= ?", (map_id, now_s)
        )

    def count_owned(self, owner: str, now_s: float) -> int:
        """The owner's intents active at ``now_s``, on every map."""
        (count,) = self._db.execute(
            "SELECT COUNT(*) FROM intents WHERE owner = ? AND expires_at_s > ?", (owner, now_s)
        ).fetchone()
        return int(count)

    def active(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The map's intents not expired at ``now_s``, by id."""
        rows = self._db.execute(
            f"SELECT {_COLUMNS} FROM intents WHERE map_id = ? AND expires_at_s > ?"
            " ORDER BY intent_id",
            (map_id, now_s),
        ).fetchall()
        return [record_of_row(*row) for row in rows]

    def neighbours(self, map_id: str, candidate: IntentRecord, now_s: float) -> list[IntentRecord]:
        """The active intents whose extent overlaps the candidate's (all if it has none)."""
        box = candidate.extent
        if box is None:
            return self.active(map_id, now_s)
        times = (candidate.expires_at_s, box.starts_at_s)
        spans = (box.max_x, box.min_x, box.max_y, box.min_y, *times)
        rows = self._db.execute(_NEIGHBOURS, (map_id, now_s, *spans)).fetchall()
        return [record_of_row(*row) for row in rows]

    def stored(self, map_id: str, intent_id: str, now_s: float | None) -> IntentRecord | None:
        """The intent as stored, if it is there (and, with ``now_s``, not expired then)."""
        rows = self._db.execute(
            f"SELECT {_COLUMNS} FROM intents WHERE map_id = ? AND intent_id = ?"
            " AND expires_at_s > ?",
            (map_id, intent_id, -math.inf if now_s is None else now_s),
        ).fetchall()
        return record_of_row(*rows[0]) if rows else None

    def insert(self, map_id: str, record: IntentRecord) -> None:
        """Add the record's row."""
        box = record.extent
        extent = (
            (None,) * 5
            if box is None
            else (box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
        )
        owned = (record.owner, record.ovn)
        self._db.execute(
            f"INSERT INTO intents (map_id, {_COLUMNS}) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (map_id, record.intent_id, record.expires_at_s, record.document, *extent, *owned),
        )

    def delete(self, map_id: str, intent_id: str) -> None:
        """Remove the intent's row."""
        self._db.execute(
            "DELETE FROM intents WHERE map_id = ? AND intent_id = ?", (map_id, intent_id)
        )

    def log(self, map_id: str, writes: Sequence[Write], at_s: float) -> None:
        """Number and log the writes, in order; drop the changes past the retained ones."""
        seq = self.latest(map_id)
        for write in writes:
            seq += 1
            self._db.execute(
                "INSERT INTO intent_changes (map_id, seq, entry) VALUES (?, ?, ?)",
                (map_id, seq, encode_change(write, at_s)),
            )
        self._db.execute(
            "DELETE FROM intent_changes WHERE map_id = ? AND seq <= ?",
            (map_id, seq - RETAINED_CHANGES),
        )

    def latest(self, map_id: str) -> int:
        """The number of the map's latest logged change, 0 when none."""
        (seq,) = self._db.execute(
            "SELECT coalesce(max(seq), 0) FROM intent_changes WHERE map_id = ?", (map_id,)
        ).fetchone()
        return int(seq)

    def changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """The logged changes numbered after ``after_seq``, oldest first, at most ``limit``."""
        rows = self._db.execute(
            "SELECT seq, entry FROM intent_changes WHERE map_id = ? AND seq > ?"
            " ORDER BY seq LIMIT ?",
            (map_id, after_seq, max(limit, 0)),
        ).fetchall()
        return [decode_change(int(seq), bytes(entry)) for seq, entry in rows]
