"""ASTM F3548-21 (v21) shapes as pydantic models: 4D volumes, states and operational intents.

The same names and fields as ``uas_standards.astm.f3548.v21.api`` (the InterUSS data types),
so that every body skyroute writes with them parses with those types. Positions are WGS84
(``lng``, ``lat``), altitudes W84 metres, times RFC 3339 in UTC (``Z``). What they mean on a
map (local metres, heights above its ground, UNIX seconds) is :mod:`service.flows.utm_wire`.
"""

from __future__ import annotations

from datetime import UTC, datetime
from enum import StrEnum
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, Field, model_validator

from service.schemas.common import Latitude, Longitude, Number, StrictModel

__all__ = [
    "MAX_VERTICES",
    "Altitude",
    "Circle",
    "LatLngPoint",
    "OperationalIntent",
    "OperationalIntentDetails",
    "OperationalIntentReference",
    "OperationalIntentState",
    "Polygon",
    "Radius",
    "Time",
    "Volume3D",
    "Volume4D",
    "parse_rfc3339",
]

MAX_VERTICES = 10_000  # F3548's OiMaxVertices: the vertices of all of an intent's volumes


class OperationalIntentState(StrEnum):
    """F3548's states of an operational intent (Ended is a deletion, not a state)."""

    ACCEPTED = "Accepted"
    ACTIVATED = "Activated"
    NONCONFORMING = "Nonconforming"
    CONTINGENT = "Contingent"


class LatLngPoint(StrictModel):
    """A point on the earth's surface, WGS84 degrees."""

    lng: Longitude = Field(description="Longitude in [-180, 180].", examples=[9.9937])
    lat: Latitude = Field(description="Latitude in [-90, 90].", examples=[53.5511])


class Radius(StrictModel):
    """A circle's radius along the ground, metres."""

    value: Number = Field(gt=0, le=100_000, description="Metres.", examples=[25.0])
    units: Literal["M"] = Field("M", description="Only metres, as F3548 allows.")


class Circle(StrictModel):
    """A circular outline: its centre and radius."""

    center: LatLngPoint
    radius: Radius


class Polygon(StrictModel):
    """A polygonal outline: simple (edges never cross), not closed, no vertex twice."""

    vertices: list[LatLngPoint] = Field(min_length=3, max_length=MAX_VERTICES)


class Altitude(StrictModel):
    """An altitude above the WGS84 ellipsoid, metres (F3548's only reference and unit)."""

    value: Number = Field(ge=-8_000, le=100_000, description="Metres.", examples=[60.0])
    reference: Literal["W84"] = Field("W84", description="The WGS84 ellipsoid.")
    units: Literal["M"] = Field("M", description="Metres.")


class Volume3D(StrictModel):
    """An outline (exactly one: polygon or circle) extruded between two altitudes."""

    outline_circle: Circle | None = None
    outline_polygon: Polygon | None = None
    altitude_lower: Altitude | None = Field(
        None, description="Its floor; required in an intent's extents, below altitude_upper."
    )
    altitude_upper: Altitude | None = Field(
        None, description="Its ceiling; required in an intent's extents."
    )

    @model_validator(mode="after")
    def _one_outline(self) -> Volume3D:
        if (self.outline_circle is None) == (self.outline_polygon is None):
            raise ValueError("give exactly one of outline_circle and outline_polygon")
        return self


def parse_rfc3339(value: str) -> datetime:
    """An RFC 3339 time in UTC (ending in ``Z``), or ``ValueError``.

    >>> parse_rfc3339("2027-01-15T08:30:00.25Z").timestamp()
    1800001800.25
    >>> parse_rfc3339("2027-01-15T08:30:00+01:00")
    Traceback (most recent call last):
    ...
    ValueError: an RFC 3339 time in UTC, ending in Z
    """
    if not value.endswith("Z") or "T" not in value:
        raise ValueError("an RFC 3339 time in UTC, ending in Z")
    try:
        moment = datetime.fromisoformat(value)
    except ValueError:
        raise ValueError("an RFC 3339 time such as 2027-01-15T08:30:00Z") from None
    if moment.utcoffset() is None or moment.utcoffset().total_seconds() != 0:  # type: ignore[union-attr]
        raise ValueError("an RFC 3339 time in UTC, ending in Z")
    return moment.astimezone(UTC)


def _is_rfc3339(value: str) -> str:
    parse_rfc3339(value)
    return value


Rfc3339 = Annotated[str, Field(max_length=40), AfterValidator(_is_rfc3339)]


class Time(StrictModel):
    """A moment: RFC 3339 in UTC."""

    value: Rfc3339 = Field(description="RFC 3339, ending in Z.", examples=["2027-01-15T08:30:00Z"])
    format: Literal["RFC3339"] = Field("RFC3339", description="Always RFC3339.")


class Volume4D(StrictModel):
    """A volume over a time window (start before end)."""

    volume: Volume3D
    time_start: Time | None = Field(None, description="Required in an intent's extents.")
    time_end: Time | None = Field(None, description="Required in an intent's extents.")


class OperationalIntentReference(BaseModel):
    """What F3548's DSS keeps of an intent; skyroute fills it for the intent's owner only.

    ``uss_base_url`` is the absolute URL of the map's airspace in skyroute (under the
    ``public_url`` setting, else the URL the request was addressed to); ``subscription_id`` the
    nil UUID (no subscription), ``uss_availability`` always ``Normal``.
    """

    id: str = Field(description="The intent's id (a UUIDv4), as intent_id.")
    manager: str = Field(description="The tenant that owns it (its API key's name).")
    uss_availability: Literal["Normal"] = "Normal"
    version: int = Field(description="1 when created, one more on every change.")
    state: OperationalIntentState
    ovn: str = Field(description="Its opaque version number: give it to change or delete it.")
    time_start: Time = Field(description="The start of its first volume.")
    time_end: Time = Field(description="The end of its last volume.")
    uss_base_url: str = Field(description="The absolute URL of the map's airspace in skyroute.")
    subscription_id: str = Field(description="The nil UUID: skyroute keeps no subscription.")


class OperationalIntentDetails(BaseModel):
    """The volumes of an intent and its priority.

    ``volumes`` are empty when it is Contingent (F3548); ``off_nominal_volumes`` are where it
    may be while Nonconforming or Contingent, empty otherwise.
    """

    volumes: list[Volume4D]
    off_nominal_volumes: list[Volume4D]
    priority: int


class OperationalIntent(BaseModel):
    """F3548's full operational intent: ``{reference, details}``."""

    reference: OperationalIntentReference
    details: OperationalIntentDetails
