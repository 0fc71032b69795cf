"""Maps in the state store as used: claimed by a tenant within its bound, marked used, expired.

Registering a map claims it for the tenant: past ``max_maps_per_tenant`` maps it is
:class:`TooManyMapsError`. Before, the maps idle for ``map_idle_expiry_s`` are removed from
the store (it keeps any with an active intent) and dropped from this process's cache: at most
once per twentieth of the expiry time per process, and again before a claim is refused. A
map read by id is marked used in the store at most once per twentieth of the expiry time per
process (a map in steady use costs a write now and then, not one per plan); a map the store
no longer has (it expired) is dropped from the cache and unknown from then on. The built-in
demo map is never in the store.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

from service.maps.cache import MapEntry
from service.problems.errors import TooManyMapsError
from service.store import MapClaim

if TYPE_CHECKING:  # the runtime holds a MapUses
    from service.app.runtime import Runtime

__all__ = ["MapUses", "claim", "still_kept"]

_MARK_SHARE = 0.05  # marked used again once this share of the expiry time has passed
_MAX_REMEMBERED = 10_000  # marks remembered before the old ones are forgotten


class MapUses:
    """When this process last marked each map used in the store (thread-safe)."""

    def __init__(self) -> None:
        self._marked: dict[str, float] = {}
        self._swept_s = -float("inf")
        self._lock = threading.Lock()

    def sweep_due(self, now_s: float, interval_s: float) -> bool:
        """Whether idle maps should be looked for again (and, if so, count it as done now)."""
        with self._lock:
            if now_s - self._swept_s < interval_s:
                return False
            self._swept_s = now_s
            return True

    def due(self, map_id: str, now_s: float, interval_s: float) -> bool:
        """Whether the map should be marked used again (and, if so, count it as marked now)."""
        with self._lock:
            last = self._marked.get(map_id)
            if last is not None and now_s - last < interval_s:
                return False
            if len(self._marked) >= _MAX_REMEMBERED:
                self._marked = {k: t for k, t in self._marked.items() if now_s - t < interval_s}
            self._marked[map_id] = now_s
            return True

    def marked(self, map_id: str, now_s: float) -> None:
        """The map was marked used at ``now_s`` (a registration)."""
        with self._lock:
            self._marked[map_id] = now_s

    def forget(self, map_id: str) -> None:
        """The map is gone from the store."""
        with self._lock:
            self._marked.pop(map_id, None)


def claim(runtime: Runtime, entry: MapEntry, tenant: str) -> None:
    """Keep the map in the store for ``tenant`` (idle maps expired first), or raise."""
    settings, now = runtime.settings, runtime.clock.unix_s()
    if runtime.map_uses.sweep_due(now, _MARK_SHARE * settings.map_idle_expiry_s):
        _expire(runtime, now)
    limit = settings.max_maps_per_tenant
    bound = MapClaim(tenant, now, limit)
    claimed = runtime.store.claim_map(entry.map_id, entry.document, bound)
    if not claimed and _expire(runtime, now):  # room made, perhaps
        claimed = runtime.store.claim_map(entry.map_id, entry.document, bound)
    if not claimed:
        raise TooManyMapsError(
            f"tenant {tenant!r} has {limit} maps registered, the most it may have; a map "
            f"nobody uses for {settings.map_idle_expiry_s:g} s is removed",
            limit=limit,
            field="map",
        )
    runtime.map_uses.marked(entry.map_id, now)


def _expire(runtime: Runtime, now_s: float) -> list[str]:
    """Remove the idle maps from the store and this process's cache; their ids."""
    gone = runtime.store.expire_maps(now_s - runtime.settings.map_idle_expiry_s, now_s)
    for map_id in gone:
        runtime.cache.discard(map_id)
        runtime.map_uses.forget(map_id)
    return gone


def still_kept(runtime: Runtime, map_id: str) -> bool:
    """Mark a registered map used (now and then); False when the store no longer has it."""
    now = runtime.clock.unix_s()
    if not runtime.map_uses.due(map_id, now, _MARK_SHARE * runtime.settings.map_idle_expiry_s):
        return True
    if runtime.store.touch_map(map_id, now):
        return True
    runtime.cache.discard(map_id)
    runtime.map_uses.forget(map_id)
    return False
