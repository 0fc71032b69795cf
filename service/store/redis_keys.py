"""The Redis store's key names, in one place: every key of a map, of a tenant, and the shared.

Under a prefix: ``map:<id>`` a map's canonical JSON, ``claimants:<id>`` the tenants that
registered it, ``maps:used`` a sorted set of every map's last use; per map, ``intents:<id>``
the documents, ``expiry:<id>`` their expiry times, ``extents:<id>`` their extents,
``owners:<id>`` their tenants and ``ovns:<id>`` their version numbers, ``starts:<id>:<k>``
their departures by how long they last (:data:`START_TIERS_S`), ``changes:<id>`` the
map's change log (a sorted set by number) and ``changeseq:<id>`` its latest number; per
tenant, ``claims:<tenant>`` the maps it registered and ``owned:<tenant>`` a sorted set of its
intents (``<map> <intent>``) by expiry.

>>> keys = RedisKeys("s:")
>>> keys.expiry("m"), keys.claims("ops"), keys.owned_member("m", "i1")
('s:expiry:m', 's:claims:ops', 'm i1')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["START_TIERS_S", "RedisKeys"]

START_TIERS_S = (600.0, 2400.0, 9600.0, 38400.0, math.inf)
"""The longest an intent of each start tier lasts (departure to expiry), seconds.

An intent is indexed by its departure in the first tier it fits, so the intents that can
overlap ``[start, end]`` depart, in tier ``k``, within ``[start - START_TIERS_S[k], end]``.
"""


@dataclass(frozen=True)
class RedisKeys:
    """The key names under ``prefix``."""

    prefix: str

    def map(self, map_id: str) -> str:
        """The map's canonical JSON."""
        return f"{self.prefix}map:{map_id}"

    def claimants(self, map_id: str) -> str:
        """The set of tenants that registered the map."""
        return f"{self.prefix}claimants:{map_id}"

    @property
    def used(self) -> str:
        """The sorted set of every map's last use (UNIX seconds)."""
        return f"{self.prefix}maps:used"

    def intents(self, map_id: str) -> str:
        """The hash of the map's intent documents."""
        return f"{self.prefix}intents:{map_id}"

    def expiry(self, map_id: str) -> str:
        """The sorted set of the map's intents by expiry."""
        return f"{self.prefix}expiry:{map_id}"

    def extents(self, map_id: str) -> str:
        """The hash of the map's intent extents (packed)."""
        return f"{self.prefix}extents:{map_id}"

    def owners(self, map_id: str) -> str:
        """The hash of the map's intents' tenants."""
        return f"{self.prefix}owners:{map_id}"

    def ovns(self, map_id: str) -> str:
        """The hash of the map's intents' version numbers."""
        return f"{self.prefix}ovns:{map_id}"

    def starts(self, map_id: str) -> tuple[str, ...]:
        """The map's start tiers: intents by departure, one sorted set per :data:`START_TIERS_S`."""
        return tuple(f"{self.prefix}starts:{map_id}:{k}" for k in range(len(START_TIERS_S)))

    def changes(self, map_id: str) -> str:
        """The sorted set of the map's logged changes, each scored by its number."""
        return f"{self.prefix}changes:{map_id}"

    def change_seq(self, map_id: str) -> str:
        """The number of the map's latest logged change."""
        return f"{self.prefix}changeseq:{map_id}"

    def of_map(self, map_id: str) -> tuple[str, ...]:
        """Every key that belongs to one map."""
        return (
            self.map(map_id),
            self.claimants(map_id),
            self.intents(map_id),
            self.expiry(map_id),
            self.extents(map_id),
            self.owners(map_id),
            self.ovns(map_id),
            *self.starts(map_id),
            self.changes(map_id),
            self.change_seq(map_id),
        )

    def suggestion(self, suggestion_id: str) -> str:
        """A refusal's suggestion planned after its answer (a string, expiring by itself)."""
        return f"{self.prefix}suggestion:{suggestion_id}"

    def claims(self, tenant: str) -> str:
        """The set of maps the tenant registered."""
        return f"{self.prefix}claims:{tenant}"

    def owned(self, tenant: str) -> str:
        """The sorted set of the tenant's intents (:meth:`owned_member`) by expiry."""
        return f"{self.prefix}owned:{tenant}"

    @staticmethod
    def owned_member(map_id: str, intent_id: str) -> str:
        """An intent's member in its tenant's :meth:`owned` set."""
        return f"{map_id} {intent_id}"
