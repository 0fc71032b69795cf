"""A refused intent's way out, as the 409 carries it: the body to send instead, and its cost."""

from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.airspace import IntentChange, IntentRequest
from service.schemas.utm import Volume4D

__all__ = ["IntentSuggestion"]


class IntentSuggestion(BaseModel):
    """The refused mission (first waypoint to last, same vehicle) planned to clear the airspace."""

    body: IntentRequest | IntentChange = Field(
        description="What to send instead (waypoints with z, departure_at, uav, and the state "
        "and priority as the refused body gave them): a refused POST's intent, to POST; a "
        "refused PUT's change, to PUT to intent_id, with the ovn that PUT presented (the "
        "intent's current one: a refusal leaves it as it was). Accepted when sent at once, "
        "unless the airspace (or the intent) changed meanwhile."
    )
    intent_id: str | None = Field(
        None,
        description="A refused PUT's intent: PUT body to .../intents/{intent_id}. Absent for a "
        "refused POST (POST body to .../intents).",
    )
    extents: list[Volume4D] | None = Field(
        None,
        description="The ASTM F3548 volumes posting it makes; null on a local map without an "
        "origin.",
    )
    reserved_area_time_m2s: float = Field(description="The area x time they reserve, m^2 s.")
    arrival_at: float = Field(description="Its arrival at the goal, UNIX seconds.")
    later_s: float = Field(
        description="How much later than the refused intent it arrives, seconds (negative: "
        "earlier)."
    )
    planning_ms: float = Field(description="How long making the suggestion took, milliseconds.")
