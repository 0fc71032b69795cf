"""Airspace intents answered: the owner's whole intent, the others' airspace, conflicts, lists.

An intent's owner sees it whole: its id, ``ovn``, ``version``, the F3548
``operational_intent`` ({reference, details}, which parses with the ``uas-standards`` types),
its path when it has one, the area x time its volumes reserve and the conflicts it is in.
Another tenant sees only the airspace it takes (:class:`ReservedAirspace`): never its id,
owner, version or ovn.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.utm import OperationalIntent, OperationalIntentState, Volume4D

__all__ = [
    "IntentConflictOut",
    "IntentList",
    "IntentResponse",
    "IntentWaypoint",
    "ReservedAirspace",
]


class IntentWaypoint(BaseModel):
    """A waypoint of an intent's path: where (map frame), how high, when (after departure)."""

    x: float = Field(description="x in metres (local map) or longitude in degrees (GeoJSON map).")
    y: float = Field(description="y in metres (local map) or latitude in degrees (GeoJSON map).")
    z: float = Field(description="Height above the map's ground, metres.")
    t: float = Field(description="Seconds after departure.")


class IntentConflictOut(BaseModel):
    """An active intent of equal or higher priority whose volumes meet this one's."""

    intent_id: str | None = Field(
        description="Its id when it is the caller's own (null: another tenant's)."
    )
    priority: int = Field(description="Its priority.")
    starts_at: float = Field(description="When the two first meet, UNIX seconds.")
    ends_at: float = Field(description="When that overlap of their volumes' windows ends.")


class ReservedAirspace(BaseModel):
    """Airspace an intent takes: where and when, never its id, owner, version or ovn."""

    departure_at: float = Field(
        description="Departure, UNIX seconds (an intent sent as extents: its first start)."
    )
    arrival_at: float | None = Field(
        description="Arrival at the path's last waypoint (null without a path), UNIX seconds."
    )
    expires_at: float = Field(description="When it stops being active: its last volume's end.")
    radius_m: float | None = Field(description="The vehicle's radius (null without a path).")
    safety_distance_m: float | None = Field(
        description="The vehicle's safety distance (null without a path)."
    )
    waypoints: list[IntentWaypoint] | None = Field(
        description="The path, t after departure (null: sent as extents)."
    )
    state: OperationalIntentState = Field(description="Its F3548 state.")
    priority: int = Field(description="Its F3548 priority.")
    volumes: list[Volume4D] | None = Field(
        description="The F3548 volumes it takes (nominal and off-nominal); null on a map "
        "without a georeference."
    )


class IntentResponse(ReservedAirspace):
    """An intent as its owner sees it."""

    intent_id: str = Field(description="Its id, a UUIDv4 (F3548 EntityID).")
    map_id: str = Field(description="The map whose airspace it reserves.")
    version: int = Field(description="1 when created, one more on every change.")
    ovn: str = Field(description="Its opaque version number: PUT and DELETE need it.")
    reserved_area_time_m2s: float = Field(
        description="The area x time its volumes reserve (the union in x, y, t), m^2 s."
    )
    conflicts: list[IntentConflictOut] = Field(
        description="Active intents of equal or higher priority that its volumes meet (one "
        "accepted over it, or met while it was not checked: Nonconforming, Contingent)."
    )
    operational_intent: OperationalIntent | None = Field(
        description="The F3548 operational intent {reference, details}; null on a map "
        "without a georeference."
    )


class IntentList(BaseModel):
    """Intents of a map: the caller's own in full, the others' airspace only."""

    map_id: str = Field(description="The map.")
    intents: list[IntentResponse] = Field(
        description="The caller's (its API key's) active intents, ordered by id."
    )
    others: list[ReservedAirspace] = Field(
        description="The airspace other tenants' active intents take, ordered by departure "
        "(then expiry), without id, owner, version or ovn."
    )
