"""A refused intent's way out, as the 409 carries it: the body to send instead, and its cost."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from service.schemas.airspace import IntentChange, IntentRequest
from service.schemas.utm import Volume4D

__all__ = ["IntentSuggestion", "KeptSuggestion"]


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


class KeptSuggestion(BaseModel):
    """A suggestion handed out after its refusal was answered (the 409's ``suggestion_url``)."""

    suggestion_id: str = Field(description="Its id, from the suggestion_url.")
    state: Literal["planning", "planned", "failed"] = Field(
        description="planning: not done yet (202, GET again after Retry-After); planned: "
        "suggestion holds it; failed: there is none, suggestion_reason says why."
    )
    suggestion: IntentSuggestion | None = Field(
        None, description="The way out, as a 409's suggestion (planned), else null."
    )
    suggestion_reason: str | None = Field(None, description="failed: why there is none.")
