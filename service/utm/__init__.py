"""F3548 operational intents as geometry: 4D volumes made from a flown path, their conflicts.

Pure geometry in a map's local metres and UNIX seconds; no web, no store (they use it).
"""

from service.utm.area_time import reserved_area_time
from service.utm.conflicts import (
    PRECISION_M,
    Extent,
    Spans,
    VolumeConflict,
    extent_of,
    first_conflict,
    spans_meet,
    spans_of,
    spans_of_limits,
    volumes_meet,
)
from service.utm.cover import discs_covering
from service.utm.volume_types import Circle, Volume, prime, prime_boxes, primed, shape_of
from service.utm.volumes import FlownPath, VolumeLimitError, VolumeSettings, volumes_of_path

__all__ = [
    "PRECISION_M",
    "Circle",
    "Extent",
    "FlownPath",
    "Spans",
    "Volume",
    "VolumeConflict",
    "VolumeLimitError",
    "VolumeSettings",
    "discs_covering",
    "extent_of",
    "first_conflict",
    "prime",
    "prime_boxes",
    "primed",
    "reserved_area_time",
    "shape_of",
    "spans_meet",
    "spans_of",
    "spans_of_limits",
    "volumes_meet",
    "volumes_of_path",
]
