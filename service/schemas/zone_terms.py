"""A flight's zone terms as request fields, one definition for every planning request.

``departure_at`` and ``authorizations`` decide which zones hold for a flight
(:class:`planner.ZoneTerms`): ``POST /v1/plan``, batches, streams and sessions take both as
they are; a fleet's missions take ``authorizations`` each (their departure is the fleet's
``departure_at`` plus their own ``departure_s``).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from service.schemas.common import Number

__all__ = ["Authorizations", "DepartureAt"]

DepartureAt = Annotated[
    Number | None,
    Field(
        ge=0,
        description="Departure in UNIX seconds (default now): which zones with active periods "
        "hold (those whose periods overlap departure to departure plus "
        "planner.time_aware.horizon_s), and, with deconflict (POST /v1/plan), where the "
        "intents are on the plan's clock.",
        examples=[1_800_000_000.0],
    ),
]

Authorizations = Annotated[
    list[Annotated[str, Field(min_length=1, max_length=200)]],
    Field(
        max_length=1_000,
        description="The zones this flight is authorised to enter, by identifier: a zone file's "
        "REQ_AUTHORIZATION zone named here does not hold for it (on a city map every zone "
        "holds so far).",
        examples=[["EDR-HH-17"]],
    ),
]
