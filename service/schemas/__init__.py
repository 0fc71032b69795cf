"""Request and response models of HTTP API v1, one module per resource, with limits and examples.

Frames: a *local* map is in metres (x east, y north); a *GeoJSON* map is a FeatureCollection in
WGS84 lon/lat (RFC 7946). Points in a request (start, goal) and in an answer (waypoints) are in
the frame of the map they refer to: ``[x, y]`` metres for local maps, ``[lon, lat]`` degrees for
GeoJSON maps. Every number must be finite: NaN and infinities are rejected.

Modules: :mod:`~service.schemas.common` (field types, names), :mod:`~service.schemas.maps`
(maps), :mod:`~service.schemas.geojson` (GeoJSON maps), :mod:`~service.schemas.plan`,
:mod:`~service.schemas.batch`, :mod:`~service.schemas.problems` (problem+json),
:mod:`~service.schemas.health`, :mod:`~service.schemas.tracks` (moving obstacles) and
:mod:`~service.schemas.streaming` (the replanning stream and session). Every name is also
importable from ``service.schemas`` itself.
"""

from service.schemas.batch import BatchItem, BatchPair, BatchRequest, BatchResponse
from service.schemas.common import (
    DEMO_MAP_ID,
    AlgorithmName,
    Endpoint,
    FrameName,
    OutputFormat,
    PlanStatusName,
    Point,
    StrictModel,
)
from service.schemas.geojson import (
    Feature,
    GeoJSONMap,
    MultiPolygonGeometry,
    OtherGeometry,
    PolygonGeometry,
)
from service.schemas.health import Health, Readiness, StoreDown, Warming
from service.schemas.maps import (
    GeoPoint,
    GridInfo,
    LocalMap,
    MapDocument,
    MapIn,
    MapReference,
    MapSummary,
    ObstacleIn,
)
from service.schemas.plan import (
    BaselineResult,
    LineStringFeature,
    PlanMetrics,
    PlanRequest,
    PlanResponse,
    QGCPlanDocument,
    Waypoint,
    Waypoint3D,
)
from service.schemas.problems import FieldError, Problem
from service.schemas.streaming import (
    STREAM_EVENTS,
    DoneData,
    FlightMetrics,
    ObservationMessage,
    PingMessage,
    PlanData,
    PositionMessage,
    ProgressData,
    PublishedZoneIn,
    ReplanData,
    ReplanReasonOut,
    ReplanStreamRequest,
    SessionStart,
    SimulationSettings,
    TimedPlan,
    ZoneIn,
    ZoneMessage,
)
from service.schemas.tracks import MovingObstacleIn, SeparationOut, TrackSample
from service.schemas.tuning import AltitudeSettings, PlannerSettings, PlanUAVSettings, UAVSettings
from service.schemas.zone_files import FileZoneOut, IgnoredZone, ZoneFileIn

__all__ = [
    "DEMO_MAP_ID",
    "STREAM_EVENTS",
    "AlgorithmName",
    "BaselineResult",
    "BatchItem",
    "BatchPair",
    "BatchRequest",
    "BatchResponse",
    "DoneData",
    "Feature",
    "FieldError",
    "FileZoneOut",
    "FlightMetrics",
    "FrameName",
    "GeoJSONMap",
    "GeoPoint",
    "GridInfo",
    "Health",
    "LineStringFeature",
    "LocalMap",
    "MapDocument",
    "IgnoredZone",
    "MapIn",
    "MapReference",
    "MapSummary",
    "MovingObstacleIn",
    "MultiPolygonGeometry",
    "ObservationMessage",
    "ObstacleIn",
    "OtherGeometry",
    "OutputFormat",
    "PingMessage",
    "PlanData",
    "PlanMetrics",
    "PlanRequest",
    "PlanResponse",
    "PlanStatusName",
    "PlannerSettings",
    "Point",
    "PolygonGeometry",
    "PositionMessage",
    "Problem",
    "ProgressData",
    "PublishedZoneIn",
    "QGCPlanDocument",
    "Readiness",
    "ReplanData",
    "ReplanReasonOut",
    "ReplanStreamRequest",
    "SeparationOut",
    "SessionStart",
    "SimulationSettings",
    "StoreDown",
    "StrictModel",
    "TimedPlan",
    "TrackSample",
    "UAVSettings",
    "ZoneFileIn",
    "ZoneIn",
    "ZoneMessage",
    "AltitudeSettings",
    "PlanUAVSettings",
    "Endpoint",
    "Warming",
    "Waypoint",
    "Waypoint3D",
]
