"""The store's interface: maps by content id, intents per map with atomic accept and expiry.

Maps and intents are bounded per tenant: a map is registered by :meth:`StateStore.claim_map`
(the tenant's maps counted, refused past a bound), kept while used (:meth:`~StateStore.touch_map`)
and removed once idle (:meth:`~StateStore.expire_maps`, never while it has an active intent); an
accept counts the owner's active intents on every map and is refused past its bound.

Documents are opaque bytes here (canonical JSON made by the caller): the store knows nothing
of geometry beyond an intent's :class:`IntentExtent`, the box and time window outside which it
meets nothing. Atomic accept takes the caller's conflict check and runs it inside the store's
own transaction, over the intents active at that moment whose extent overlaps the candidate's
(its neighbours: the others cannot conflict with it, and are not read), so two processes that
race to accept conflicting intents cannot both win.

A refusal's suggestion planned after its 409 was answered is kept for a while
(:meth:`StateStore.keep_suggestion`), so that any replica can hand it out.

Every intent carries an opaque version number (its ``ovn``, kept beside the document): an
update or a release may require the one the caller read (compare-and-set), and every accept,
update and release is logged, in the same transaction, as an :class:`IntentChange` of its map
(numbered from 1 without gaps; the latest :data:`RETAINED_CHANGES` are kept); an update's entry
keeps the record it replaced too.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

from service.problems.errors import StoreUnavailableError, TooManyIntentsError

__all__ = [
    "RETAINED_CHANGES",
    "ChangeKind",
    "ConflictCheck",
    "IntentChange",
    "IntentExtent",
    "IntentRecord",
    "IntentUpdate",
    "MapClaim",
    "MultiConflictCheck",
    "UpdateOutcome",
    "StateStore",
    "StoreUnavailableError",
    "TooManyIntentsError",
]


@dataclass(frozen=True)
class MapClaim:
    """A tenant's registration of a map at ``now_s``, allowed while it has under ``max_maps``."""

    tenant: str
    now_s: float
    max_maps: int


@dataclass(frozen=True)
class IntentExtent:
    """Where and from when an intent can meet another: its reach's box (metres), its departure.

    The box holds every point of its path widened by all the distance it keeps (radius and
    safety distance); it is active from ``starts_at_s`` until its record's ``expires_at_s``.
    """

    min_x: float
    min_y: float
    max_x: float
    max_y: float
    starts_at_s: float


@dataclass(frozen=True)
class IntentRecord:
    """An intent as stored: its id, when it stops being active (UNIX seconds), its document.

    ``extent`` says where and when it can meet another (None: anywhere, any time; records
    written before extents); ``owner`` is the tenant it counts against (None: nobody); ``ovn``
    its opaque version number, which an update or release may be asked to match (None: a
    record written before versions, matched only by None).
    """

    intent_id: str
    expires_at_s: float
    document: bytes
    extent: IntentExtent | None = None
    owner: str | None = None
    ovn: str | None = None

    def may_meet(self, other: IntentRecord) -> bool:
        """Whether the two extents overlap in space and time (True when either has none).

        >>> a = IntentRecord("a", 20.0, b"", IntentExtent(0, 0, 10, 10, 5.0))
        >>> b = IntentRecord("b", 30.0, b"", IntentExtent(10, 10, 20, 20, 20.0))
        >>> a.may_meet(b), a.may_meet(IntentRecord("c", 30.0, b"", IntentExtent(11, 0, 20, 9, 0)))
        (True, False)
        >>> a.may_meet(IntentRecord("d", 40.0, b"", IntentExtent(0, 0, 10, 10, 21.0)))
        False
        """
        mine, theirs = self.extent, other.extent
        if mine is None or theirs is None:
            return True
        return (
            mine.min_x <= theirs.max_x
            and theirs.min_x <= mine.max_x
            and mine.min_y <= theirs.max_y
            and theirs.min_y <= mine.max_y
            and mine.starts_at_s <= other.expires_at_s
            and theirs.starts_at_s <= self.expires_at_s
        )


ConflictCheck = Callable[[Sequence[IntentRecord]], "IntentRecord | None"]
"""Given the active intents, the one the candidate conflicts with, or None."""

MultiConflictCheck = Callable[[IntentRecord, Sequence[IntentRecord]], "IntentRecord | None"]
"""Given one candidate of many and its neighbours (active intents and the candidates before it),
the one it conflicts with, or None."""

UpdateOutcome = Literal["updated", "stale", "missing", "conflict"]
ChangeKind = Literal["created", "changed", "deleted"]

RETAINED_CHANGES = 10_000
"""How many of a map's latest changes the store keeps (older ones are dropped as new come)."""


@dataclass(frozen=True)
class IntentUpdate:
    """What an update or a release did: its ``outcome``, and the record that tells why.

    ``"updated"``: written (``current`` is the new record; for a release, the removed one).
    ``"stale"``: the stored ovn is not the expected one (``current`` is the stored record).
    ``"missing"``: no such active intent (``current`` is None). ``"conflict"``: the update met
    an active intent (``current`` is that one). Nothing is written unless ``"updated"``.
    """

    outcome: UpdateOutcome
    current: IntentRecord | None = None


@dataclass(frozen=True)
class IntentChange:
    """One entry of a map's change log: the ``seq``-th change, made at ``at_s`` (UNIX seconds).

    ``record`` is the intent as written (``"created"``, ``"changed"``), or as it was when it
    was removed (``"deleted"``); ``previous`` is, for a ``"changed"``, the record it replaced
    (None otherwise, and for a change logged before the log kept it). An intent that merely
    expires is not logged: its record's ``expires_at_s`` says when.
    """

    seq: int
    kind: ChangeKind
    intent_id: str
    record: IntentRecord
    at_s: float
    previous: IntentRecord | None = None


class StateStore(Protocol):
    """Maps by content id and airspace intents by map; every method is thread-safe."""

    def get_map(self, map_id: str) -> bytes | None:
        """A map's canonical JSON, or None when no process registered it."""

    def claim_map(self, map_id: str, document: bytes, claim: MapClaim) -> bool:
        """Keep the map for the claim's tenant, used now; False (nothing kept) past its bound.

        A map the tenant has already claimed is only marked used. Atomic: two claims of one
        tenant never both take its last place.
        """

    def touch_map(self, map_id: str, now_s: float) -> bool:
        """Mark a kept map used at ``now_s``; whether it is kept (False: expired, or never)."""

    def expire_maps(self, used_before_s: float, now_s: float) -> list[str]:
        """Remove the idle maps: their ids.

        Idle: last used before ``used_before_s``, and no intent active at ``now_s``. Their
        claims and (expired) intents go with them.
        """

    def accept_intent(
        self,
        map_id: str,
        candidate: IntentRecord,
        conflict: ConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> IntentRecord | None:
        """Atomically: add ``candidate`` unless ``conflict`` finds an active intent it meets.

        ``conflict`` is given the active intents that :meth:`IntentRecord.may_meet` the
        candidate, ordered by id. Returns None when accepted, else the conflicting intent
        (nothing is written). Intents expired at ``now_s`` are dropped first and never conflict.
        With ``max_owned``, a candidate whose owner has that many intents active at ``now_s``
        (on every map) raises :class:`TooManyIntentsError` before any check.
        """

    def accept_intents(
        self,
        map_id: str,
        candidates: Sequence[IntentRecord],
        conflict: MultiConflictCheck,
        now_s: float,
        max_owned: int | None = None,
    ) -> tuple[int, IntentRecord] | None:
        """Atomically: add every candidate, or none of them.

        ``conflict`` is given each candidate in turn with its neighbours: the active intents
        and the candidates before it that :meth:`IntentRecord.may_meet` it, ordered by id.
        Returns None when all were accepted (each logged ``"created"``), else the index of the
        first refused candidate and the record it met (nothing is written). With
        ``max_owned``, the owners' active intents and every candidate are counted together:
        past the bound :class:`TooManyIntentsError` is raised before any check.
        """

    def update_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None,
        candidate: IntentRecord,
        conflict: ConflictCheck | None,
        now_s: float,
    ) -> IntentUpdate:
        """Atomically: replace an active intent by ``candidate`` if its ovn is ``expected_ovn``.

        ``candidate`` has the id ``intent_id`` (else ``ValueError``). ``conflict`` (None: no
        check) is given the active intents other than this one that may meet the candidate,
        ordered by id. Outcomes as :class:`IntentUpdate` says; ``"updated"`` is logged
        ``"changed"``. Intents expired at ``now_s`` are dropped first (an expired one is
        ``"missing"``).
        """

    def active_intents(self, map_id: str, now_s: float) -> list[IntentRecord]:
        """The intents of a map not expired at ``now_s``, ordered by id."""

    def intents_near(self, map_id: str, near: IntentRecord, now_s: float) -> list[IntentRecord]:
        """Those of :meth:`active_intents` that ``near`` may meet (:meth:`IntentRecord.may_meet`).

        Read through the store's index, as an accept reads a candidate's neighbours.
        """

    def intent_by_id(self, map_id: str, intent_id: str, now_s: float) -> IntentRecord | None:
        """The one of :meth:`active_intents` whose id is ``intent_id``, or None (read alone)."""

    def release_intent(
        self,
        map_id: str,
        intent_id: str,
        expected_ovn: str | None = None,
        *,
        now_s: float | None = None,
    ) -> IntentUpdate:
        """Atomically: remove an intent, if its ovn is ``expected_ovn`` (when one is given).

        ``"updated"`` (removed, logged ``"deleted"`` with the removed record), ``"stale"`` or
        ``"missing"``. With ``now_s``, an intent expired then is ``"missing"`` and the change
        is logged at ``now_s``; without it, any stored intent is removed, logged at the clock's
        time.
        """

    def intent_changes(self, map_id: str, after_seq: int, limit: int) -> list[IntentChange]:
        """The map's logged changes numbered after ``after_seq``, oldest first, at most ``limit``.

        The first one is numbered ``after_seq + 1`` unless that one is no longer retained
        (then the oldest retained comes first: the caller sees the gap). A map removed by
        :meth:`expire_maps` loses its log: its numbers start again from 1, so a caller whose
        ``after_seq`` is past :meth:`latest_change` must read again from 0.
        """

    def latest_change(self, map_id: str) -> int:
        """The number of the map's latest logged change (0 when none)."""

    def keep_suggestion(
        self, suggestion_id: str, document: bytes, expires_at_s: float, now_s: float
    ) -> None:
        """Keep a suggestion (opaque JSON) until ``expires_at_s``, replacing any of that id.

        The suggestions expired at ``now_s`` may go.
        """

    def read_suggestion(self, suggestion_id: str, now_s: float) -> bytes | None:
        """A kept suggestion's document, or None (never kept, or expired at ``now_s``)."""

    def ping(self) -> None:
        """Raise :class:`StoreUnavailableError` when the store cannot be reached."""

    def close(self) -> None:
        """Release connections."""
