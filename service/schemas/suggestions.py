"""A refused intent's way out, as the 409 carries it: the intent to post instead, and its cost."""

from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.airspace import IntentRequest
from service.schemas.utm import Volume4D

__all__ = ["IntentSuggestion"]


class IntentSuggestion(BaseModel):
    """The refused mission (first waypoint to last, same vehicle) planned to clear the airspace."""

    body: IntentRequest = Field(
        description="The intent to post (waypoints with z, departure_at, uav, state, priority): "
        "accepted when posted at once, unless the airspace changed meanwhile."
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
