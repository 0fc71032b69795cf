"""The Redis store: maps and intents shared by replicas on many machines.

The keys are :class:`~service.store.redis_keys.RedisKeys`; maps (claims, use, expiry) are
:class:`~service.store.redis_maps.RedisMaps`. An intent's extent is five little-endian
doubles (box and departure). An accept is an optimistic transaction: WATCH the map's
documents and expiries (and the owner's intents, when they are bounded), pick the active
intents whose extent overlaps the candidate's on the server (a read-only Lua script, so no
other extent crosses the network), read the documents of only those, run the conflict check,
then MULTI/EXEC the insert; if another client changed the map's intents in between, EXEC fails and
the whole step runs again (a bounded number of times) on the new state. An intent written
without an extent (by an older version) is every candidate's neighbour. An intent's owner is
kept beside it, and the owner's intents in a sorted set by expiry, counted before an accept.

:meth:`RedisStore.ping` (``/readyz``) goes through a connection of its own with a short
timeout: a server that does not answer is reported within half a second.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from typing import Any, TypeVar, cast

import redis
from redis.client import Pipeline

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
from service.store.redis_keys import RedisKeys
from service.store.redis_maps import RedisMaps

__all__ = ["RedisStore"]

T = TypeVar("T")

_MAX_ATTEMPTS = 200  # optimistic retries of one accept before it is reported as contended
_TIMEOUT_S = 5.0
_PING_TIMEOUT_S = 0.5


_EXTENT = struct.Struct("<5d")  # min_x, min_y, max_x, max_y, starts_at_s
_NEIGHBOURS_LUA = """
local live = redis.call('ZRANGEBYSCORE', KEYS[1], ARGV[1], '+inf', 'WITHSCORES')
local min_x, min_y = tonumber(ARGV[2]), tonumber(ARGV[3])
local max_x, max_y = tonumber(ARGV[4]), tonumber(ARGV[5])
local starts, expires = tonumber(ARGV[6]), tonumber(ARGV[7])
local near = {}
for i = 1, #live, 2 do
  local packed = redis.call('HGET', KEYS[2], live[i])
  local keep = true
  if packed and #packed == 40 then
    local x0, y0, x1, y1, s = struct.unpack('<ddddd', packed)
    keep = x0 <= max_x and min_x <= x1 and y0 <= max_y and min_y <= y1
      and s <= expires and starts <= tonumber(live[i + 1])
  end
  if keep then
    near[#near + 1] = live[i]
    near[#near + 1] = live[i + 1]
  end
end
return near
"""


class RedisStore:
    """A :class:`~service.store.StateStore` on a Redis server (``redis://host:port/db``)."""

    def __init__(self, url: str, prefix: str = "skyroute:") -> None:
        self.prefix = prefix
        self._redis = redis.Redis.from_url(
            url, socket_timeout=_TIMEOUT_S, socket_connect_timeout=_TIMEOUT_S
        )
        self._keys = RedisKeys(prefix)
        self._maps = RedisMaps(self._redis, self._keys)
        self._probe = redis.Redis.from_url(
            url, socket_timeout=_PING_TIMEOUT_S, socket_connect_timeout=_PING_TIMEOUT_S
        )

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None."""
        found: bytes | None = cast(Any, self._call(lambda: self._redis.get(self._keys.map(map_id))))
        return found

    def claim_map(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Keep the map for the tenant (:meth:`RedisMaps.claim`)."""
        return self._call(lambda: self._maps.claim(map_id, document, claim))

    def touch_map(self, map_id: str, now_s: float) -> bool:
        """Mark the map used; whether it is kept."""
        return self._call(lambda: self._maps.touch(map_id, now_s))

    def expire_maps(self, used_before_s: float, now_s: float) -> list[str]:
        """Remove the idle maps without active intents (:meth:`RedisMaps.expire`)."""
        return self._call(lambda: self._maps.expire(used_before_s, now_s))

    def accept_intent(
        self,
        map_id: str,
        candidate: IntentRecord,
        conflict: ConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> IntentRecord | None:
        """WATCH, read, check, MULTI/EXEC; again from the start when a rival wrote first."""
        keys = self._keys
        watched = [keys.intents(map_id), keys.expiry(map_id)]
        if candidate.owner is not None:
            watched.append(keys.owned(candidate.owner))
        try:
            with self._redis.pipeline() as pipe:
                for _ in range(_MAX_ATTEMPTS):
                    try:
                        pipe.watch(*watched)
                        self._check_owned(pipe, candidate, now_s, max_owned)
                        expired = pipe.zrangebyscore(keys.expiry(map_id), "-inf", now_s)
                        found = conflict(self._read_neighbours(pipe, map_id, candidate, now_s))
                        if found is not None:
                            pipe.unwatch()
                            return found
                        pipe.multi()
                        self._queue_removal(pipe, map_id, expired)
                        self._queue_insert(pipe, map_id, candidate, now_s)
                        pipe.execute()
                        return None
                    except redis.WatchError:
                        continue
        except redis.RedisError as error:
            raise StoreUnavailableError("the redis state store does not answer") from error
        raise StoreUnavailableError(
            f"the intents of map {map_id} stayed too contended to commit; retry"
        )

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
        return self._call(lambda: self._read_active(self._redis, map_id, now_s))

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Remove an intent from every key in one transaction; whether it was there."""
        keys = self._keys

        def release() -> IntentUpdate:
            owner = cast(Any, self._redis.hget(keys.owners(map_id), intent_id))
            with self._redis.pipeline(transaction=True) as pipe:
                self._queue_removal(pipe, map_id, [intent_id])
                if owner is not None:
                    member = keys.owned_member(map_id, intent_id)
                    pipe.zrem(keys.owned(owner.decode(errors="replace")), member)
                removed, *_ = pipe.execute()  # the documents' hash first
            return IntentUpdate("updated" if removed else "missing")

        return self._call(release)

    def ping(self) -> None:
        """Raise when the server does not answer within half a second."""
        self._call(self._probe.ping)

    def close(self) -> None:
        """Close the connection pools."""
        self._redis.close()
        self._probe.close()

    def _check_owned(
        self, pipe: Pipeline, candidate: IntentRecord, now_s: float, max_owned: int | None
    ) -> None:
        if max_owned is None or candidate.owner is None:
            return
        count = cast(Any, pipe.zcount(self._keys.owned(candidate.owner), f"({now_s!r}", "+inf"))
        if count >= max_owned:
            pipe.unwatch()
            raise TooManyIntentsError(
                f"tenant {candidate.owner!r} has {count} active intents, the most it may have",
                limit=max_owned,
            )

    def _queue_insert(
        self, pipe: Pipeline, map_id: str, record: IntentRecord, now_s: float
    ) -> None:
        keys = self._keys
        pipe.hset(keys.intents(map_id), record.intent_id, record.document)
        pipe.zadd(keys.expiry(map_id), {record.intent_id: record.expires_at_s})
        if record.extent is not None:
            box = record.extent
            packed = _EXTENT.pack(box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
            pipe.hset(keys.extents(map_id), record.intent_id, packed)
        if record.owner is not None:
            owned = keys.owned(record.owner)
            pipe.hset(keys.owners(map_id), record.intent_id, record.owner)
            pipe.zadd(owned, {keys.owned_member(map_id, record.intent_id): record.expires_at_s})
            pipe.zremrangebyscore(owned, "-inf", now_s)  # the owner's expired intents

    def _queue_removal(self, pipe: Pipeline, map_id: str, intent_ids: Sequence[Any]) -> None:
        """Queue the removal of intents from the map's keys (the documents' hash first)."""
        if not intent_ids:
            return
        keys = self._keys
        for key in (keys.intents(map_id), keys.extents(map_id), keys.owners(map_id)):
            pipe.hdel(key, *intent_ids)
        pipe.zrem(keys.expiry(map_id), *intent_ids)

    def _read_neighbours(
        self, pipe: Pipeline, map_id: str, candidate: IntentRecord, now_s: float
    ) -> list[IntentRecord]:
        """The active intents whose extent overlaps the candidate's (documents of those only)."""
        if candidate.extent is None:
            return self._read_active(pipe, map_id, now_s)
        box = candidate.extent
        bounds = (box.min_x, box.min_y, box.max_x, box.max_y, box.starts_at_s)
        keys = (self._keys.expiry(map_id), self._keys.extents(map_id))
        args = (f"({now_s!r}", *(repr(float(v)) for v in bounds), repr(candidate.expires_at_s))
        flat: list[bytes] = cast(Any, pipe.eval(_NEIGHBOURS_LUA, len(keys), *keys, *args))
        near = [(flat[i], float(flat[i + 1])) for i in range(0, len(flat), 2)]
        return self._records(pipe, self._keys.intents(map_id), near)

    def _read_active(
        self, client: redis.Redis | Pipeline, map_id: str, now_s: float
    ) -> list[IntentRecord]:
        live: list[tuple[bytes, float]] = cast(
            Any,
            client.zrangebyscore(self._keys.expiry(map_id), f"({now_s!r}", "+inf", withscores=True),
        )
        return self._records(client, self._keys.intents(map_id), live)

    def _records(
        self, client: redis.Redis | Pipeline, hash_key: str, live: Sequence[tuple[bytes, float]]
    ) -> list[IntentRecord]:
        """The records of these (id, expiry) pairs whose documents are there, ordered by id."""
        if not live:
            return []
        documents: list[bytes | None] = cast(
            Any, client.hmget(hash_key, [intent_id for intent_id, _ in live])
        )
        records = [
            IntentRecord(intent_id.decode(errors="replace"), float(expires), bytes(document))
            for (intent_id, expires), document in zip(live, documents, strict=True)
            if document is not None
        ]
        return sorted(records, key=lambda record: record.intent_id)

    def _call(self, work: Callable[[], T]) -> T:
        try:
            return work()
        except redis.RedisError as error:
            raise StoreUnavailableError("the redis state store does not answer") from error
