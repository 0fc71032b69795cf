"""The SQLite store's later schema: what a file of an older version gains when it is opened.

Beside the first tables (maps, intents): the tenants' map claims, each map's last use, each
intent's extent (box and departure), owner and version number (ovn), with their indexes, and
the maps' change logs (``intent_changes``: a map's changes by number, each an entry of
:mod:`service.store.change_entries`). :func:`upgrade` adds what a file lacks under the write
lock, so processes that open one file at once each wait for the one before and find it done.
Intents of an older file have no extent (every candidate's neighbour), no owner (nobody's
bound) and no ovn (matched by None only); its maps count as used at the upgrade, and their
logs start at the first change after it. :func:`check_shape` refuses a file whose tables of
these names are neither shape (another program's).
"""

from __future__ import annotations

import sqlite3

from service.store.base import StoreUnavailableError

__all__ = ["check_shape", "upgrade"]

_FIRST_COLUMNS = {
    "maps": ("map_id", "document"),
    "intents": ("map_id", "intent_id", "expires_at_s", "document"),
    "map_claims": ("tenant", "map_id"),
    "intent_changes": ("map_id", "seq", "entry"),
    "suggestions": ("suggestion_id", "document", "expires_at_s"),
}

_MAP_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS map_claims (tenant TEXT NOT NULL, map_id TEXT NOT NULL,"
    " PRIMARY KEY (tenant, map_id))",
    "CREATE INDEX IF NOT EXISTS map_claims_by_map ON map_claims (map_id)",
)
_INTENT_COLUMNS = (
    ("min_x", "REAL"),
    ("min_y", "REAL"),
    ("max_x", "REAL"),
    ("max_y", "REAL"),
    ("starts_at_s", "REAL"),
    ("owner", "TEXT"),
    ("ovn", "TEXT"),
)
_CHANGE_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS intent_changes (map_id TEXT NOT NULL, seq INTEGER NOT NULL,"
    " entry BLOB NOT NULL, PRIMARY KEY (map_id, seq))",
)
_INTENT_INDEXES = (
    # Every column a neighbour search filters on, so it reads no row (a row's columns after
    # its document sit behind the document's overflow pages) until it has found the neighbours.
    "DROP INDEX IF EXISTS intents_by_place",
    "CREATE INDEX IF NOT EXISTS intents_by_extent ON intents"
    " (map_id, expires_at_s, starts_at_s, min_x, max_x, min_y, max_y)",
    "CREATE INDEX IF NOT EXISTS intents_by_owner ON intents (owner, expires_at_s)",
)


def _later_columns(table: str) -> set[str]:
    if table == "maps":
        return {"last_used_s"}
    if table == "intents":
        return {name for name, _ in _INTENT_COLUMNS}
    return set()


def check_shape(db: sqlite3.Connection, name: str) -> None:
    """Raise when a table of ours is there with other columns (nothing is written).

    A table's columns are its first ones, then any that :func:`upgrade` adds.

    >>> db = sqlite3.connect(":memory:")
    >>> _ = db.execute("CREATE TABLE maps (map_id TEXT, document BLOB, last_used_s REAL)")
    >>> check_shape(db, "state.sqlite3")
    >>> _ = db.execute("CREATE TABLE intents (id INTEGER, body TEXT)")
    >>> check_shape(db, "state.sqlite3")
    Traceback (most recent call last):
    ...
    service.problems.errors.StoreUnavailableError: the state file state.sqlite3 holds a table intents of another shape (columns id, body; expected map_id, intent_id, expires_at_s, document): move it away and start again
    """  # noqa: E501
    for table, first in _FIRST_COLUMNS.items():
        found = tuple(str(row[1]) for row in db.execute(f"PRAGMA table_info({table})"))
        later = set(found[len(first) :])
        if found and (found[: len(first)] != first or not later <= _later_columns(table)):
            raise StoreUnavailableError(
                f"the state file {name} holds a table {table} of another shape "
                f"(columns {', '.join(found)}; expected {', '.join(first)}): "
                "move it away and start again"
            )


def upgrade(db: sqlite3.Connection) -> None:
    """Add what the file lacks, in one write transaction (``sqlite3.Error`` propagates)."""
    db.execute("BEGIN IMMEDIATE")
    try:
        _add_intent_columns(db)
        _add_map_use(db)
        for statement in _CHANGE_SCHEMA:
            db.execute(statement)
    except BaseException:
        db.execute("ROLLBACK")
        raise
    db.execute("COMMIT")


def _columns(db: sqlite3.Connection, table: str) -> set[str]:
    return {str(row[1]) for row in db.execute(f"PRAGMA table_info({table})")}


def _add_intent_columns(db: sqlite3.Connection) -> None:
    present = _columns(db, "intents")
    for name, kind in _INTENT_COLUMNS:
        if name not in present:
            db.execute(f"ALTER TABLE intents ADD COLUMN {name} {kind}")
    for statement in _INTENT_INDEXES:
        db.execute(statement)


def _add_map_use(db: sqlite3.Connection) -> None:
    for statement in _MAP_SCHEMA:
        db.execute(statement)
    if "last_used_s" not in _columns(db, "maps"):
        db.execute("ALTER TABLE maps ADD COLUMN last_used_s REAL")
    db.execute(
        "UPDATE maps SET last_used_s = CAST(strftime('%s', 'now') AS REAL)"
        " WHERE last_used_s IS NULL"
    )
    db.execute("CREATE INDEX IF NOT EXISTS maps_by_use ON maps (last_used_s)")
