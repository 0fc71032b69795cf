"""The Redis store's intent records: read whole on the server, written and logged atomically.

A record lives in the map's hashes (document, extent, owner, ovn), its expiry sorted set and
one start tier (its departure, by how long it lasts); :func:`read_records` gathers them in one
read-only Lua script (:mod:`service.store.redis_scripts`: the active intents, those whose
extent overlaps a candidate's, or one), so no other extent crosses the network. An extent is
five little-endian doubles (box and departure); an intent written without one (by an older
version) is every candidate's neighbour. An accept's inserts are one script,
:meth:`MapIntents.commit`; an update's or release's writes are queued on a pipeline after
``multi()``: :func:`queue_insert`, :func:`queue_removal` and :func:`queue_log`, whose script
numbers the change from the map's counter and keeps the latest
:data:`~service.store.base.RETAINED_CHANGES`, inside the same EXEC. Both write a record the
same way (the script's writes are :func:`queue_insert`'s).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import redis
from redis.client import Pipeline

from service.store.base import (
    RETAINED_CHANGES,
    IntentChange,
    IntentExtent,
    IntentRecord,
)
from service.store.change_entries import Write, decode_change, encode_change
from service.store.redis_keys import START_TIERS_S, RedisKeys
from service.store.redis_scripts import COMMIT, DROP_EXPIRED_LUA, LOG_LUA, RECORDS

__all__ = ["Commit", "MapIntents", "Selection"]

_EXTENT = struct.Struct("<5d")  # min_x, min_y, max_x, max_y, starts_at_s
_FIELDS = 6  # id, expiry, document, extent, owner, ovn
_NO_BOUND = "-1e308"  # below every expiry: stored intents, expired or not


@dataclass(frozen=True)
class Selection:
    """Which records to read: active after ``after_s`` (None: any stored), and of those which.

    ``near`` (a candidate): those whose extent overlaps its own; ``intent_id``: that one only;
    neither: all.
    """

    after_s: float | None
    near: IntentRecord | None = None
    intent_id: str | None = None

    def arguments(self) -> list[str]:
        """The script's ARGV."""
        after = _NO_BOUND if self.after_s is None else repr(self.after_s)
        if self.intent_id is not None:
            return [after, "one", self.intent_id]
        if self.near is None or self.near.extent is None:
            return [after, "all"]
        box = self.near.extent
        bounds = (box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
        spans = (repr(span) for span in START_TIERS_S)  # repr(math.inf) is 'inf'
        return [
            after,
            "near",
            *(repr(float(v)) for v in bounds),
            repr(self.near.expires_at_s),
            *spans,
        ]


@dataclass(frozen=True)
class Commit:
    """What :meth:`MapIntents.commit` did: ``done``, or why not.

    ``latest`` is the map's latest change number; when not done, ``owned`` holds each owner's
    active intents if the bound stopped it (else None: an intent that may meet a candidate was
    written after ``seen``, or the log cannot tell).
    """

    done: bool
    latest: int
    owned: dict[str, int] | None = None


def _start_tier(record: IntentRecord) -> tuple[int, float]:
    """The start tier an intent is indexed in, and its departure there.

    >>> _start_tier(IntentRecord("a", 1_000.0, b"", IntentExtent(0, 0, 1, 1, 500.0)))
    (0, 500.0)
    >>> _start_tier(IntentRecord("b", 1_000.0, b""))  # no extent: met by every candidate
    (4, -inf)
    """
    if record.extent is None:
        return len(START_TIERS_S) - 1, -math.inf
    departs = record.extent.starts_at_s
    lasts = record.expires_at_s - departs
    return next(k for k, span in enumerate(START_TIERS_S) if lasts <= span), departs


def _text(raw: bytes | None) -> str | None:
    return None if raw is None else raw.decode(errors="replace")


def _record(fields: Sequence[Any]) -> IntentRecord:
    intent_id, expires, document, packed, owner, ovn = fields
    extent = None
    if isinstance(packed, bytes) and len(packed) == _EXTENT.size:
        extent = IntentExtent(*_EXTENT.unpack(packed))
    return IntentRecord(
        intent_id.decode(errors="replace"),
        float(expires),
        bytes(document),
        extent,
        _text(owner),
        _text(ovn),
    )


class MapIntents:
    """The intent keys of one map: reads on a client or watching pipeline, queued writes."""

    def __init__(self, keys: RedisKeys, map_id: str) -> None:
        self._keys = keys
        self.map_id = map_id

    def read_records(
        self, client: redis.Redis | Pipeline, selection: Selection
    ) -> list[IntentRecord]:
        """The selected records whose documents are there, ordered by id."""
        return self.read_with_latest(client, selection)[1]

    def read_with_latest(
        self, client: redis.Redis | Pipeline, selection: Selection
    ) -> tuple[int, list[IntentRecord]]:
        """The map's latest change number and the selected records, read at one instant."""
        keys, m = self._keys, self.map_id
        names = (
            *(keys.expiry(m), keys.intents(m), keys.extents(m), keys.owners(m), keys.ovns(m)),
            keys.change_seq(m),
            *keys.starts(m),
        )
        flat = cast(list[Any], RECORDS.run(client, names, selection.arguments()))
        records = [_record(flat[i : i + _FIELDS]) for i in range(1, len(flat), _FIELDS)]
        return int(flat[0]), sorted(records, key=lambda record: record.intent_id)

    def commit(
        self,
        client: redis.Redis,
        candidates: Sequence[IntentRecord],
        seen: int,
        now_s: float,
        max_owned: int | None,
    ) -> Commit:
        """Insert the candidates and log them in one script, expired intents dropped first.

        Not done when an intent that may meet a candidate was written after change ``seen``
        (or the log cannot tell), or an owner's active intents would pass ``max_owned``.
        """
        keys, m = self._keys, self.map_id
        owners = sorted({c.owner for c in candidates if c.owner is not None})
        names = (
            *(keys.expiry(m), keys.intents(m), keys.extents(m), keys.owners(m), keys.ovns(m)),
            *(keys.change_seq(m), keys.changes(m), *keys.starts(m)),
            *(keys.owned(owner) for owner in owners),
        )
        bound = -1 if max_owned is None else max_owned
        fields: list[Any] = [seen, repr(now_s), RETAINED_CHANGES, bound, len(candidates)]
        for candidate in candidates:
            fields += self._commit_fields(candidate, owners, now_s)
        flat = cast(list[Any], COMMIT.run(client, names, fields))
        if flat[0] == b"done":
            return Commit(True, int(flat[1]))
        if flat[0] == b"owned":
            counts = {owner: int(n) for owner, n in zip(owners, flat[2:], strict=True)}
            return Commit(False, int(flat[1]), counts)
        return Commit(False, int(flat[1]))

    def _commit_fields(self, record: IntentRecord, owners: list[str], now_s: float) -> list[Any]:
        box = record.extent
        packed = (
            b""
            if box is None
            else _EXTENT.pack(box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
        )
        tier, departs = _start_tier(record)
        owner_set = 0 if record.owner is None else owners.index(record.owner) + 1
        return [
            record.intent_id,
            repr(record.expires_at_s),
            record.document,
            packed,
            record.owner or "",
            record.ovn or "",
            tier + 1,
            repr(departs),
            owner_set,
            encode_change(Write("created", record), now_s),
            self._keys.owned_member(self.map_id, record.intent_id),
        ]

    def queue_dropping_expired(self, pipe: Pipeline, now_s: float) -> None:
        """Queue the removal, on the server, of the map's intents expired at ``now_s``."""
        keys, m = self._keys, self.map_id
        hashes = (keys.intents(m), keys.extents(m), keys.owners(m), keys.ovns(m))
        names = (keys.expiry(m), *hashes, *keys.starts(m))
        pipe.eval(DROP_EXPIRED_LUA, len(names), *names, repr(now_s), len(hashes))

    def queue_insert(self, pipe: Pipeline, record: IntentRecord, now_s: float) -> None:
        """Queue the record's writes (over none of its id: remove the old one first)."""
        keys, m, intent_id = self._keys, self.map_id, record.intent_id
        pipe.hset(keys.intents(m), intent_id, record.document)
        pipe.zadd(keys.expiry(m), {intent_id: record.expires_at_s})
        tier, departs = _start_tier(record)
        pipe.zadd(keys.starts(m)[tier], {intent_id: departs})
        if record.extent is not None:
            box = record.extent
            packed = _EXTENT.pack(box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
            pipe.hset(keys.extents(m), intent_id, packed)
        if record.ovn is not None:
            pipe.hset(keys.ovns(m), intent_id, record.ovn)
        if record.owner is not None:
            owned = keys.owned(record.owner)
            pipe.hset(keys.owners(m), intent_id, record.owner)
            pipe.zadd(owned, {keys.owned_member(m, intent_id): record.expires_at_s})
            pipe.zremrangebyscore(owned, "-inf", now_s)  # the owner's expired intents

    def queue_removal(self, pipe: Pipeline, intent_ids: Sequence[str | bytes]) -> None:
        """Queue the removal of intents from the map's keys (the documents' hash first)."""
        if not intent_ids:
            return
        keys, m = self._keys, self.map_id
        for key in (keys.intents(m), keys.extents(m), keys.owners(m), keys.ovns(m)):
            pipe.hdel(key, *intent_ids)
        pipe.zrem(keys.expiry(m), *intent_ids)
        for tier in keys.starts(m):
            pipe.zrem(tier, *intent_ids)

    def queue_disowning(self, pipe: Pipeline, record: IntentRecord) -> None:
        """Queue the removal of a stored record from its owner's intents."""
        if record.owner is not None:
            member = self._keys.owned_member(self.map_id, record.intent_id)
            pipe.zrem(self._keys.owned(record.owner), member)

    def queue_log(self, pipe: Pipeline, writes: Sequence[Write], at_s: float) -> None:
        """Queue the writes' entries, each numbered by the map's counter when EXEC runs."""
        names = (self._keys.change_seq(self.map_id), self._keys.changes(self.map_id))
        for write in writes:
            entry = encode_change(write, at_s)
            pipe.eval(LOG_LUA, len(names), *names, entry, RETAINED_CHANGES)

    def changes(
        self, client: redis.Redis | Pipeline, after_seq: int, limit: int
    ) -> list[IntentChange]:
        """The logged changes numbered after ``after_seq``, oldest first, at most ``limit``."""
        if limit <= 0:
            return []
        key = self._keys.changes(self.map_id)
        members = cast(list[bytes], client.zrangebyscore(key, f"({after_seq}", "+inf", 0, limit))
        found = []
        for member in members:
            seq, _, entry = member.partition(b" ")
            found.append(decode_change(int(seq), entry))
        return found

    def latest(self, client: redis.Redis | Pipeline) -> int:
        """The number of the map's latest logged change, 0 when none."""
        seq = cast(bytes | None, client.get(self._keys.change_seq(self.map_id)))
        return 0 if seq is None else int(seq)
