"""Shared field types of the HTTP schemas: strict finite numbers, coordinates, ids, names.

Numbers are strict: a JSON number (integer or not), never a string or a boolean, and never NaN
or an infinity. Algorithm and status names are the planner's enums (``planner.Algorithm``,
``planner.PlanStatus``), so a new planner algorithm is a new accepted name without an edit here.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field
from pydantic_core import PydanticCustomError

from planner import Algorithm, PlanStatus

__all__ = [
    "DEMO_MAP_ID",
    "MAX_MAP_ITEMS",
    "AlgorithmName",
    "Coordinate",
    "Endpoint",
    "Finite",
    "Flag",
    "FrameName",
    "FreeJSON",
    "GeoPosition",
    "HeightAboveGround",
    "Latitude",
    "LocalPosition",
    "Longitude",
    "MapId",
    "Number",
    "OutputFormat",
    "PlanStatusName",
    "Point",
    "StrictModel",
]

DEMO_MAP_ID = "demo"
# A map's obstacles (a GeoJSON map's features) as parsed, at most: a ceiling over the settings'
# limits, which decide (max_obstacles; a city's max_city_obstacles, 500,000 by default)
MAX_MAP_ITEMS = 1_000_000
_COORD_LIMIT = 1e7  # metres: 10,000 km either way of the origin is plenty for a city

AlgorithmName = Algorithm  # the planner's names: astar_apf, astar_smooth, astar, apf
PlanStatusName = PlanStatus  # reached, local_minimum, oscillation, iteration_limit, collision
OutputFormat = Literal["json", "geojson", "qgc_plan", "wpl"]
FrameName = Literal["local", "wgs84"]

# Numbers are strict: a JSON number (integer or not), never a string or a boolean.
Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Flag = Annotated[bool, Field(strict=True)]
Finite = Number
Coordinate = Annotated[Number, Field(ge=-_COORD_LIMIT, le=_COORD_LIMIT)]
Longitude = Annotated[Number, Field(ge=-180, le=180)]
Latitude = Annotated[Number, Field(ge=-90, le=90)]
LocalPosition = tuple[Coordinate, Coordinate]
Point = Annotated[
    tuple[Coordinate, Coordinate],
    Field(
        description="[x, y] in metres for a local map, [lon, lat] in degrees for a GeoJSON map.",
        examples=[[8.0, 8.0]],
    ),
]
HeightAboveGround = Annotated[Number, Field(ge=0, le=10_000)]  # metres
Endpoint = Annotated[
    tuple[Coordinate, Coordinate] | tuple[Coordinate, Coordinate, HeightAboveGround],
    Field(
        description="[x, y] in metres for a local map, [lon, lat] in degrees for a GeoJSON map, "
        "on the ground; [x, y, z] or [lon, lat, z] in the air, z metres above ground (the plan "
        "is then at a level, see uav.altitude).",
        examples=[[8.0, 8.0]],
    ),
]
GeoPosition = tuple[Longitude, Latitude] | tuple[Longitude, Latitude, Finite]
# No pattern: an id that names no map, well-formed or not, is 404 unknown_map on every route
# (the path parameters' rule too), never a validation error; the length bounds the echo.
MapId = Annotated[
    str,
    Field(
        max_length=100,
        description="Content hash of a registered map (sha256 of its canonical JSON, 64 hex "
        "digits), or 'demo' for the built-in demo district; any other id is 404 unknown_map.",
        examples=["demo"],
    ),
]


def _finite_json(value: Any) -> Any:
    """Reject NaN and infinities anywhere inside free-form JSON (GeoJSON properties)."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            raise PydanticCustomError("finite_number", "Input should be a finite number")
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return value


FreeJSON = Annotated[Any, AfterValidator(_finite_json)]


class StrictModel(BaseModel):
    """A request model: unknown fields and non-finite numbers are refused."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
