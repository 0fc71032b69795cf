"""Conflicts between intents, exactly in 4D over their volumes, with F3548's priorities.

A candidate is refused only by an active intent of equal or higher priority whose volumes
meet its own (:func:`service.utm.first_conflict`: outlines within 1 cm, bands and windows
overlapping); a lower one it meets is accepted over, and learns of it on read
(:func:`conflicts_of`: the active intents of equal or higher priority its volumes meet). The
refusal names the intent met only when it is the caller's own.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from service.app.runtime import Runtime
from service.flows.airspace_reads import TenantView, readable_near
from service.flows.intent_documents import StoredIntent
from service.maps.cache import MapEntry
from service.problems.errors import IntentConflictError
from service.schemas.intent_answers import IntentConflictOut
from service.store import ConflictCheck, IntentRecord
from service.utm import VolumeConflict, first_conflict, spans_of

__all__ = ["Met", "conflict_error", "conflicts_of", "volume_check"]


@dataclass(frozen=True)
class Met:
    """The intent a candidate met, and where and when (the volumes' indices, the overlap)."""

    other: StoredIntent
    hit: VolumeConflict


def _outranks(other: StoredIntent, intent: StoredIntent) -> bool:
    """Whether ``other`` may refuse (or be in conflict with) ``intent``: priority not lower."""
    return other.priority >= intent.priority and other.intent_id != intent.intent_id


def volume_check(
    runtime: Runtime, entry: MapEntry, candidate: StoredIntent, found: list[Met]
) -> ConflictCheck:
    """The store's check of ``candidate``: the first neighbour that refuses it (into ``found``)."""
    mine = candidate.airspace
    spans = spans_of(mine)

    def conflict(neighbours: Sequence[IntentRecord]) -> IntentRecord | None:
        found.clear()
        for record, other in readable_near(runtime, entry, neighbours, spans):
            if not _outranks(other, candidate):
                continue
            hit = first_conflict(mine, other.airspace, spans)
            if hit is not None:
                found.append(Met(other, hit))
                return record
        return None

    return conflict


def conflict_error(
    tenant: str, candidate: StoredIntent, met: Met, field: str
) -> IntentConflictError:
    """The refusal: it names the intent met only when it is ``tenant``'s (the caller's) own.

    ``time_s`` is seconds after the refused intent's departure, ``conflict_at`` UNIX seconds:
    the start of the overlap of the two volumes' windows.
    """
    other, hit = met.other, met.hit
    if other.owner == tenant:
        what, named = f"accepted intent {other.intent_id!r}", other.intent_id
    else:
        what, named = "airspace another tenant reserved", None
    return IntentConflictError(
        f"the intent's volume {hit.mine} meets volume {hit.theirs} of {what} (priority "
        f"{other.priority}, not lower than its {candidate.priority}) for "
        f"{hit.end_s - hit.start_s:.3g} s",
        intent_id=named,
        time_s=hit.start_s - candidate.departure_at,
        conflict_at=hit.start_s,
        field=field,
    )


def conflicts_of(intent: StoredIntent, view: TenantView) -> list[IntentConflictOut]:
    """The active intents of equal or higher priority that the intent's volumes meet."""
    found = []
    for other in view.near(intent):
        if not _outranks(other, intent):
            continue
        hit = first_conflict(intent.airspace, other.airspace)
        if hit is not None:
            named = other.intent_id if other.owner == view.tenant else None
            found.append(
                IntentConflictOut(
                    intent_id=named,
                    priority=other.priority,
                    starts_at=hit.start_s,
                    ends_at=hit.end_s,
                )
            )
    return found
