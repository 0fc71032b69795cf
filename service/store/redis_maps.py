"""The Redis store's maps: claimed per tenant (bounded), marked used, removed once idle.

A claim is an optimistic transaction (:func:`~service.store.redis_transactions.optimistic`)
that WATCHes the tenant's claims, so two claims of one tenant never both take its last place. A
map is removed only when it is still idle and has no active intent
at the moment of removal (WATCH on the use set and the map's intents), with every key of it
and its place in each claimant's claims. A map written before claims (no use recorded) starts
being tracked at its first use.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import redis
from redis.client import Pipeline

from service.store.base import MapClaim
from service.store.redis_keys import RedisKeys
from service.store.redis_scripts import StoredScript
from service.store.redis_transactions import optimistic

__all__ = ["RedisMaps"]

_MAX_ATTEMPTS = 50  # optimistic retries of one claim or removal

_TOUCH = StoredScript("""
if redis.call('EXISTS', KEYS[1]) == 1 then
  redis.call('ZADD', KEYS[2], 'GT', ARGV[1], ARGV[2])
  return 1
end
return 0
""")


class RedisMaps:
    """Claims, use and expiry of maps on one Redis connection pool (errors propagate)."""

    def __init__(self, client: redis.Redis, keys: RedisKeys) -> None:
        self._redis = client
        self._keys = keys

    def claim(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Keep the map for the tenant, used now; False when the tenant has its most."""
        keys = self._keys
        claims = keys.claims(claim.tenant)

        def attempt(pipe: Pipeline) -> bool:
            if not pipe.sismember(claims, map_id) and pipe.scard(claims) >= claim.max_maps:
                return False
            pipe.multi()
            pipe.set(keys.map(map_id), document, nx=True)
            pipe.zadd(keys.used, {map_id: claim.now_s}, gt=True)  # added, or made later
            pipe.sadd(claims, map_id)
            pipe.sadd(keys.claimants(map_id), claim.tenant)
            return True

        return self._transaction(attempt, claims)

    def touch(self, map_id: str, now_s: float) -> bool:
        """Mark the map used (never earlier than before); whether it is kept."""
        keys = (self._keys.map(map_id), self._keys.used)
        return bool(_TOUCH.run(self._redis, keys, (repr(now_s), map_id)))

    def expire(self, used_before_s: float, now_s: float) -> list[str]:
        """Remove every map idle since before ``used_before_s``; their ids."""
        idle = cast(Any, self._redis.zrangebyscore(self._keys.used, "-inf", f"({used_before_s!r}"))
        removed = []
        for raw in idle:
            map_id = raw.decode(errors="replace")
            if self._remove_if_idle(map_id, used_before_s, now_s):
                removed.append(map_id)
        return removed

    def _remove_if_idle(self, map_id: str, used_before_s: float, now_s: float) -> bool:
        keys = self._keys

        def attempt(pipe: Pipeline) -> bool:
            used = cast(Any, pipe.zscore(keys.used, map_id))
            active = cast(Any, pipe.zcount(keys.expiry(map_id), f"({now_s!r}", "+inf"))
            if used is None or float(used) >= used_before_s or active:
                return False
            claimants = cast(Any, pipe.smembers(keys.claimants(map_id)))
            pipe.multi()
            pipe.delete(*keys.of_map(map_id))
            pipe.zrem(keys.used, map_id)
            for tenant in claimants:
                pipe.srem(keys.claims(tenant.decode(errors="replace")), map_id)
            return True

        return self._transaction(attempt, keys.used, keys.expiry(map_id), keys.claimants(map_id))

    def _transaction(self, attempt: Callable[[Pipeline], bool], *watched: str) -> bool:
        """What ``attempt`` returns, its writes committed (:func:`optimistic`)."""
        contended = "the redis state store's maps stayed too contended; retry"
        return optimistic(self._redis, attempt, watched, _MAX_ATTEMPTS, contended)
