"""The 4D volumes (F3548 Volume4D, in a map's local frame) that wholly contain a flown path.

Units: metres in the map's local frame (x east, y north), heights in metres above the map's
ground, times in UNIX seconds.

>>> path = FlownPath(
...     points_m=np.array([[0.0, 0.0], [100.0, 0.0]]),
...     heights_m=np.array([30.0, 30.0]),
...     times_s=np.array([0.0, 25.0]),
...     reach_m=1.1,
...     hold_until_s=55.0,
... )
>>> volumes = volumes_of_path(path, VolumeSettings())
>>> [(round(v.start_s, 2), round(v.end_s, 2)) for v in volumes]  # 3 stretches of 8.33 s, the hold
[(-5.0, 13.33), (3.33, 21.67), (11.67, 30.0), (20.0, 55.0)]
>>> volumes[0].lower_m, volumes[0].upper_m, volumes[-1].vertex_count
(25.0, 35.0, 12)
"""

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from service.utm.stretches import Stretch, cut_into_stretches, merged_neighbours
from service.utm.volume_types import Volume, prime

__all__ = ["FlownPath", "VolumeLimitError", "VolumeSettings", "volumes_of_path"]

SIMPLIFY_START_M = 0.01
"""The first tolerance a stretch's polyline is simplified with (its buffer grows by as much)."""


@dataclass(frozen=True)
class VolumeSettings:
    """How much a path's volumes widen it, and how finely they cut it.

    ``max_volume_s`` is the longest stretch of flight one volume covers (longer when the
    vertex limit needs it); ``max_vertices`` is F3548's OiMaxVertices for one intent;
    ``quarter_segments`` is how many edges stand for a quarter circle in an outline (few keep
    the vertex count low; the outline still circumscribes the true round ends).
    """

    position_uncertainty_m: float = 2.0
    vertical_uncertainty_m: float = 5.0
    time_uncertainty_s: float = 5.0
    max_volume_s: float = 10.0
    max_vertices: int = 10_000
    quarter_segments: int = 3

    def __post_init__(self) -> None:
        uncertainties = (
            self.position_uncertainty_m,
            self.vertical_uncertainty_m,
            self.time_uncertainty_s,
        )
        if min(uncertainties) < 0 or not all(math.isfinite(u) for u in uncertainties):
            raise ValueError("uncertainties are finite and not negative")
        if not (self.max_volume_s > 0 and math.isfinite(self.max_volume_s)):
            raise ValueError("max_volume_s is a positive number of seconds")
        if self.quarter_segments < 1:
            raise ValueError("quarter_segments is at least 1")
        if self.max_vertices < 4 * self.quarter_segments + 2:
            raise ValueError("max_vertices cannot hold one buffered segment")


@dataclass(frozen=True)
class FlownPath:
    """A flight as it is planned: where (local metres), how high, and when.

    ``points_m`` is n x 2, ``heights_m`` and ``times_s`` are n long (times non-decreasing); the
    UAV moves linearly between samples, keeps ``reach_m`` (radius + safety distance) around
    itself, and holds at its last point until ``hold_until_s``.
    """

    points_m: npt.NDArray[np.float64]
    heights_m: npt.NDArray[np.float64]
    times_s: npt.NDArray[np.float64]
    reach_m: float
    hold_until_s: float

    def __post_init__(self) -> None:
        count = len(self.times_s)
        if count == 0 or np.shape(self.points_m) != (count, 2) or len(self.heights_m) != count:
            raise ValueError("a flown path has n >= 1 points (n x 2), heights (n) and times (n)")
        if np.any(np.diff(self.times_s) < 0):
            raise ValueError("a flown path's times never decrease")
        if not self.reach_m >= 0:
            raise ValueError("reach_m is not negative")


class VolumeLimitError(ValueError):
    """The path's volumes cannot be brought within the vertex limit (a degenerate path)."""


def volumes_of_path(path: FlownPath, settings: VolumeSettings) -> tuple[Volume, ...]:
    """Tight volumes whose union wholly contains the flight and its reach, at every instant.

    The flight is cut into stretches of at most ``settings.max_volume_s`` (a wait is flight
    time too; neighbouring waits at one point become one volume); each stretch's outline is
    its polyline buffered by reach + position uncertainty (circumscribing the true round ends),
    its band its heights widened by the vertical uncertainty (floored at 0), its window its
    times widened by the time uncertainty, so a flight early or late by up to that much stays
    inside. The hold at the last point is the last stretch: it ends at ``path.hold_until_s``.
    While the total vertices exceed ``settings.max_vertices``, neighbouring stretches merge
    (longer windows); when one stretch is left, its polyline is simplified by a growing
    tolerance and its buffer grows by as much (Douglas-Peucker keeps every point of the
    polyline within the tolerance of the simplified one).
    """
    stretches = cut_into_stretches(path, settings.max_volume_s)
    tolerance = SIMPLIFY_START_M
    for _ in range(64):  # at most log2(stretches) merges, then ~40 doublings of the tolerance
        volumes = _volumes_of(stretches, path, settings, tolerance)
        if sum(v.vertex_count for v in volumes) <= settings.max_vertices:
            return volumes
        if len(stretches) > 1:
            stretches = merged_neighbours(stretches)
        else:
            tolerance *= 2.0
    raise VolumeLimitError(f"no volumes within {settings.max_vertices} vertices")


def _outlines(
    stretches: list[Stretch], settings: VolumeSettings, reach_m: float, tolerance_m: float
) -> list[npt.NDArray[np.float64]]:
    """Each stretch's outline (counter-clockwise vertices, not closed), all made at once."""
    # Round ends of ``segments`` equal steps per quarter, their vertices on a circle of the
    # circumscribing radius, so each edge stays a whole reach off the end point. The turns are
    # mitred and squared off at that radius (GEOS's round joins take uneven steps, up to 1.5
    # times as wide, which would cut into the reach).
    segments = settings.quarter_segments
    reach = reach_m + settings.position_uncertainty_m + tolerance_m
    circumscribing = reach / math.cos(math.pi / (4 * segments))
    lines = shapely.simplify(_lines_of(stretches), tolerance_m, preserve_topology=False)
    buffers = shapely.buffer(
        lines, circumscribing, quad_segs=segments, join_style="mitre", mitre_limit=1.0
    )
    rings = shapely.reverse(shapely.normalize(shapely.polygons(shapely.get_exterior_ring(buffers))))
    coords, owners = shapely.get_coordinates(rings, return_index=True)
    ends = np.searchsorted(owners, np.arange(len(stretches)), side="right")
    starts = np.concatenate([[0], ends[:-1]])
    return [coords[start : end - 1] for start, end in zip(starts, ends, strict=True)]  # unclosed


def _volumes_of(
    stretches: list[Stretch], path: FlownPath, settings: VolumeSettings, tolerance_m: float
) -> tuple[Volume, ...]:
    outlines = _outlines(stretches, settings, path.reach_m, tolerance_m)
    time_margin = settings.time_uncertainty_s
    height_margin = settings.vertical_uncertainty_m
    volumes = []
    for stretch, vertices in zip(stretches, outlines, strict=True):
        start, end = stretch.start_s - time_margin, stretch.end_s + time_margin
        if stretch.holds_until_end:
            end = max(path.hold_until_s, stretch.flight_end_s + time_margin)
        volumes.append(
            Volume(
                outline=tuple((x, y) for x, y in vertices.tolist()),
                circle=None,
                lower_m=max(0.0, float(np.min(stretch.heights_m)) - height_margin),
                upper_m=max(0.0, float(np.max(stretch.heights_m)) + height_margin),
                start_s=float(start),
                end_s=float(end),
            )
        )
    if outlines:
        owners = np.repeat(np.arange(len(outlines)), [len(vertices) for vertices in outlines])
        prime(volumes, np.concatenate(outlines), owners)
    return tuple(volumes)


def _lines_of(stretches: list[Stretch]) -> npt.NDArray[np.object_]:
    """Each stretch's polyline (repeated points dropped; a point where it stays), made at once."""
    points = np.concatenate([s.points_m for s in stretches])
    owners = np.repeat(np.arange(len(stretches)), [len(s.points_m) for s in stretches])
    first = np.r_[True, owners[1:] != owners[:-1]]
    kept = first | np.r_[False, np.any(np.diff(points, axis=0) != 0, axis=1)]
    points, owners = points[kept], owners[kept]
    counts = np.bincount(owners, minlength=len(stretches))
    lines = np.empty(len(stretches), dtype=object)
    still = counts == 1
    lines[still] = shapely.points(points[still[owners]])
    moving = ~still[owners]
    if moving.any():  # into ``lines``: the still ones' places are left as they are
        shapely.linestrings(points[moving], indices=owners[moving], out=lines)
    return lines
