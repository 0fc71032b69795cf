"""Airspace subscriptions: the area asked for, and the events of its stream.

``POST /v1/airspace/{map_id}/subscriptions/stream`` answers ``text/event-stream``. Every event
has a name, an ``id`` (a change's number in the map's change log, what ``Last-Event-ID``
resumes after) and JSON data of the model named after it in :data:`SUBSCRIPTION_EVENTS`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from service.schemas.common import StrictModel
from service.schemas.intent_answers import ReservedAirspace
from service.schemas.problems import Problem
from service.schemas.utm import OperationalIntent, Volume4D

__all__ = [
    "SUBSCRIPTION_EVENTS",
    "ChangeKind",
    "ExpiredData",
    "GapData",
    "IntentChangeData",
    "OwnIntent",
    "SubscribedData",
    "SubscriptionRequest",
]

ChangeKind = Literal["created", "changed", "deleted"]


class SubscriptionRequest(StrictModel):
    """The area and time to watch: an F3548 Volume4D (as a subscription's ``extents``)."""

    extents: Volume4D = Field(
        description="F3548 Volume4D in WGS84 and W84 metres; without altitudes or times it is "
        "unbounded there. Needs a georeferenced map. Past its time_end the stream ends "
        "(event expired)."
    )


class OwnIntent(ReservedAirspace):
    """The subscriber's own intent as changed: whole, with its id, version and ovn.

    Its ``conflicts`` are not computed for an event: ``GET`` the intent for them.
    """

    intent_id: str = Field(description="Its id.")
    version: int = Field(description="Its version after the change (as it was, if deleted).")
    ovn: str = Field(description="Its ovn after the change (the last one, if deleted).")
    reserved_area_time_m2s: float = Field(description="The area x time its volumes reserve.")
    operational_intent: OperationalIntent | None = Field(
        description="The F3548 operational intent {reference, details}."
    )


class IntentChangeData(BaseModel):
    """Events ``created``, ``changed``, ``deleted``: an intent that meets the area, as written.

    The caller's own intent comes whole under ``intent``; another tenant's only as the airspace
    it takes, under ``airspace`` (no id, owner, version or ovn). A deleted intent is as it was.
    """

    seq: int = Field(description="The change's number in the map's log (the event's id).")
    kind: ChangeKind = Field(description="What happened to the intent.")
    changed_at: float = Field(description="When, UNIX seconds.")
    inside: bool = Field(
        description="Whether it is in the area after the change: false for a deletion, and "
        "for a change that took the intent out of it (drop it), on a live stream and on one "
        "resumed with Last-Event-ID alike."
    )
    intent: OwnIntent | None = Field(description="The caller's own intent, else null.")
    airspace: ReservedAirspace | None = Field(
        description="Another tenant's intent: the airspace it takes; else null."
    )


class SubscribedData(BaseModel):
    """Event ``subscribed`` (first, id ``after_seq``): the stream reads the log after it."""

    map_id: str = Field(description="The map watched.")
    after_seq: int = Field(
        description="The log's number the stream starts after: the latest change at the start "
        "(read the area's intents now with POST .../intents/query: the events that follow "
        "are every change since), or the Last-Event-ID resumed after."
    )


class GapData(BaseModel):
    """Event ``gap`` (first, instead of ``subscribed``): the changes after the resumed id are lost.

    The log keeps the latest changes of a map only (and a map removed while idle loses its
    log). Read the area's intents again (``POST .../intents/query``) and replace what was
    kept; the stream goes on after ``after_seq``.
    """

    map_id: str = Field(description="The map watched.")
    requested_after: int = Field(description="The Last-Event-ID that was sent.")
    oldest_kept: int | None = Field(description="The oldest change the log still has (null: none).")
    after_seq: int = Field(description="The latest change now: the stream goes on after it.")


class ExpiredData(BaseModel):
    """Event ``expired`` (last): the area's time_end has passed, nothing more can meet it."""

    time_end: float = Field(description="The area's end, UNIX seconds.")


SUBSCRIPTION_EVENTS: dict[str, type[BaseModel]] = {
    "subscribed": SubscribedData,
    "gap": GapData,
    "created": IntentChangeData,
    "changed": IntentChangeData,
    "deleted": IntentChangeData,
    "expired": ExpiredData,
    "error": Problem,
}
