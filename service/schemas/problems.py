"""The error body: application/problem+json (RFC 9457) with a stable code and field errors."""

from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.suggestions import IntentSuggestion

__all__ = ["FieldError", "Problem"]


class FieldError(BaseModel):
    """One validation failure."""

    field: str = Field(description="Where, as a path into the request body.", examples=["start"])
    message: str = Field(description="What is wrong.")
    type: str = Field(description="Kind of failure (pydantic's error type).")


class Problem(BaseModel):
    """An error, as application/problem+json (RFC 9457), with a stable code."""

    type: str = Field(
        description="URI of the problem type.", examples=["urn:skyroute:problem:start_in_obstacle"]
    )
    title: str = Field(description="Short summary of the problem type.")
    status: int = Field(description="HTTP status code.", examples=[422])
    detail: str = Field(description="What happened in this case.")
    code: str = Field(description="Stable machine-readable code.", examples=["start_in_obstacle"])
    field: str | None = Field(None, description="The offending request field, if one is.")
    instance: str | None = Field(None, description="The request path.")
    obstacle_id: str | None = Field(None, description="The obstacle involved, if one is.")
    intent_id: str | None = Field(
        None, description="The accepted airspace intent it conflicts with (intent_conflict)."
    )
    time_s: float | None = Field(
        None,
        description="When the conflict happens, seconds after the request's departure (the "
        "clock of its waypoints' t), if it is timed.",
    )
    conflict_at: float | None = Field(
        None,
        description="When the conflict happens, UNIX seconds (intent_conflict: the clock of "
        "departure_at).",
    )
    current_version: int | None = Field(
        None, description="The intent's version now (stale_ovn: GET it for its current ovn)."
    )
    suggestion: IntentSuggestion | None = Field(
        None,
        description="intent_conflict: the refused mission planned to clear the airspace, ready "
        "to POST (a refused POST) or PUT (a refused PUT, to its intent_id, with the same ovn); "
        "null (with suggestion_reason) when there is none: an intent or change sent as "
        "extents, a change of state or priority alone, or no plan found within the service's "
        "intent_suggestion_deadline_s.",
    )
    suggestion_reason: str | None = Field(
        None, description="intent_conflict: why there is no suggestion (suggestion is null)."
    )
    suggestion_url: str | None = Field(
        None,
        description="intent_conflict: where to GET the suggestion when it was still planning "
        "as another check arrived (the refusal was answered at once; suggestion is null).",
    )
    errors: list[FieldError] | None = Field(None, description="All validation failures.")
