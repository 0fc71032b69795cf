"""F3548 volumes of the 50-mission Hamburg fleet: area x time reserved, vertices, conflicts.

::

    python -m bench.suites.utm_volumes              # 50 missions, seed 11 (the fleet suite's)
    python -m bench.suites.utm_volumes --missions 12

The fleet of :mod:`bench.suites.fleet` (its crossing missions on Hamburg 1 km2, planned with
:func:`planner.fleet.prioritized.plan_fleet` and its default hold at the goal) is turned into
volumes: each plan flown at the UAV's cruise height (30 m; the plans are flat), its reach the
UAV's radius plus its safety distance, cut by :func:`service.utm.volumes_of_path` with the
default :class:`service.utm.VolumeSettings` (and a few others beside, for comparison). Prints a
Markdown table: the area x time the volumes reserve (the measure of each plan's union in
(x, y, t), summed over the plans) against Flight Blender's default (each path's lon/lat box
padded by 0.0005 degrees on every side, held from departure until arrival plus the hold), the
ratio (target <= 1/5), the vertices per plan (max, median), and the pairs of plans whose
volumes meet exactly (:func:`service.utm.first_conflict` over every pair).
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely

from bench.common.datasets import data_root, load_footprints
from bench.common.markdown import num, table
from bench.suites.fleet import crossing_missions
from planner import (
    FleetConfig,
    FleetProblem,
    LocalFrame,
    Motion,
    UAVConfig,
    build_map,
    conflict_between,
    plan_fleet,
    warm_up,
)
from service.utm import (
    FlownPath,
    Volume,
    VolumeConflict,
    VolumeSettings,
    first_conflict,
    reserved_area_time,
    shape_of,
    volumes_of_path,
)

__all__ = ["PADDING_DEG", "VolumesRow", "flight_blender_area_time", "main", "measure"]

PADDING_DEG = 0.0005
"""Flight Blender's default padding of a path's lon/lat bounding box, each side."""

CRUISE_HEIGHT_M = 30.0
SEED = 11


@dataclass(frozen=True)
class VolumesRow:
    """One set of volume settings over the fleet's plans, and what they reserve."""

    label: str
    area_time_m2s: float
    flight_blender_m2s: float
    max_vertices: int
    median_vertices: float
    median_volumes: float
    conflicting_pairs: int
    pairs: int
    pair_check_us: float  # median wall time of one first_conflict over a pair of plans

    @property
    def ratio(self) -> float:
        """Ours over Flight Blender's."""
        return self.area_time_m2s / self.flight_blender_m2s


def flown_path_of(motion: Motion, height_m: float) -> FlownPath:
    """A fleet plan's motion (its hold already at the end of its path) as a flat flown path."""
    times = np.asarray(motion.path.times_s, dtype=float)
    return FlownPath(
        np.asarray(motion.path.points, dtype=float),
        np.full(len(times), height_m),
        times,
        motion.radius_m + motion.safety_distance_m,
        float(times[-1]),
    )


def flight_blender_area_time(motion: Motion, frame: LocalFrame) -> float:
    """The path's lon/lat box padded by :data:`PADDING_DEG`, in m^2 at the map, x its span.

    >>> frame = LocalFrame(9.99, 53.55)
    >>> from planner.core.timed_path import TimedPath
    >>> still = Motion("u", 0.5, 0.6, TimedPath([[0.0, 0.0], [0.0, 0.0]], [0.0, 10.0]))
    >>> round(flight_blender_area_time(still, frame) / 10)  # 0.001 deg: 111.3 m x 66.3 m
    7377
    """
    points = np.asarray(motion.path.points, dtype=float)
    lon, lat = frame.to_lonlat(points[:, 0], points[:, 1])
    box = shapely.box(
        float(np.min(lon)) - PADDING_DEG,
        float(np.min(lat)) - PADDING_DEG,
        float(np.max(lon)) + PADDING_DEG,
        float(np.max(lat)) + PADDING_DEG,
    )
    area_m2 = frame.project(box.segmentize(PADDING_DEG / 10)).area
    return float(area_m2 * (motion.end_s - motion.start_s))


def measure(
    label: str, motions: Sequence[Motion], frame: LocalFrame, settings: VolumeSettings
) -> VolumesRow:
    """The fleet's volumes with ``settings``: what they reserve, their vertices, their conflicts."""
    plans = [volumes_of_path(flown_path_of(m, CRUISE_HEIGHT_M), settings) for m in motions]
    vertices = [sum(v.vertex_count for v in volumes) for volumes in plans]
    conflicts, walls = _conflicting_pairs(plans)
    return VolumesRow(
        label=label,
        area_time_m2s=sum(reserved_area_time(volumes) for volumes in plans),
        flight_blender_m2s=sum(flight_blender_area_time(m, frame) for m in motions),
        max_vertices=max(vertices),
        median_vertices=float(statistics.median(vertices)),
        median_volumes=float(statistics.median(len(volumes) for volumes in plans)),
        conflicting_pairs=conflicts,
        pairs=len(walls),
        pair_check_us=1e6 * float(statistics.median(walls)),
    )


def _conflicting_pairs(plans: list[tuple[Volume, ...]]) -> tuple[int, list[float]]:
    conflicts, walls = 0, []
    for i, mine in enumerate(plans):
        for theirs in plans[i + 1 :]:
            started = time.perf_counter()
            found = first_conflict(mine, theirs)
            walls.append(time.perf_counter() - started)
            conflicts += found is not None
    return conflicts, walls


@dataclass(frozen=True)
class Meeting:
    """Why two plans' volumes meet: how close the UAVs come, when both fly, and where."""

    first: str
    second: str
    closest_m: float | None  # None: never in the airspace at one time
    window_s: tuple[float, float]
    from_endpoint_m: float  # the meeting place's distance to the nearest start or goal


def meetings(motions: Sequence[Motion], settings: VolumeSettings) -> list[Meeting]:
    """Each pair of plans whose volumes meet, with the motions' own closest approach."""
    plans = [volumes_of_path(flown_path_of(m, CRUISE_HEIGHT_M), settings) for m in motions]
    found = []
    for i, j in itertools.combinations(range(len(plans)), 2):
        conflict = first_conflict(plans[i], plans[j])
        if conflict is not None:
            found.append(_meeting(motions[i], motions[j], plans[i], plans[j], conflict))
    return found


def _meeting(
    a: Motion, b: Motion, mine: tuple[Volume, ...], theirs: tuple[Volume, ...], c: VolumeConflict
) -> Meeting:
    anywhere = conflict_between(replace(a, safety_distance_m=1e9), b)  # the closest approach
    place = shape_of(mine[c.mine]).buffer(0.01).intersection(shape_of(theirs[c.theirs]))
    ends = np.vstack([m.path.points[[0, -1]] for m in (a, b)])
    centre = np.asarray(place.centroid.coords[0])
    return Meeting(
        a.id,
        b.id,
        None if anywhere is None else anywhere.distance_m,
        (c.start_s, c.end_s),
        float(np.min(np.hypot(*(ends - centre).T))),
    )


def _why_lines(found: list[Meeting], settings: VolumeSettings, reach_m: float) -> list[str]:
    apart = 2 * (reach_m + settings.position_uncertainty_m)
    never = [m for m in found if m.closest_m is None]
    close = [m for m in found if m.closest_m is not None and m.closest_m < apart]
    depot = [m for m in found if m.from_endpoint_m <= 30.0]
    lines = [
        f"Why the default volumes of {len(found)} pairs meet: {len(never)} pairs are never in "
        f"the air at one time (they meet through the time uncertainty alone); {len(close)} come "
        f"within {apart:.1f} m (two reaches plus two position uncertainties) at one instant; "
        f"the others pass one place at different times within a stretch's window. "
        f"{len(depot)} of them meet within 30 m of a start or goal (depots: endpoints are "
        f"5 m apart there, and a plan holds at its goal).",
        "",
    ]
    headers = ["pair", "closest approach m", "overlap window s", "from a start or goal m"]
    rows = [
        [
            f"{m.first}-{m.second}",
            "never together" if m.closest_m is None else num(m.closest_m, 1),
            f"{m.window_s[0]:.1f} to {m.window_s[1]:.1f}",
            num(m.from_endpoint_m, 0),
        ]
        for m in found
    ]
    return lines + table(headers, rows)


def fleet_motions(missions: int) -> tuple[list[Motion], LocalFrame]:
    """The fleet suite's crossing missions on Hamburg 1 km2, planned as a fleet, as motions."""
    root = data_root()
    if root is None:
        raise SystemExit("no benchmark data (set SKYROUTE_BENCH_DATA)")
    warm_up()
    footprints = load_footprints(root, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    uav = UAVConfig()
    chosen = crossing_missions(city, missions, SEED, uav)
    result = plan_fleet(FleetProblem(city, tuple(chosen), fleet=FleetConfig()))
    return [p.motion for p in result.plans], footprints.frame


def _row(row: VolumesRow) -> list[str]:
    return [
        row.label,
        num(row.area_time_m2s / 1e6, 2),
        num(row.flight_blender_m2s / 1e6, 1),
        f"1/{row.flight_blender_m2s / row.area_time_m2s:.0f}",
        str(row.max_vertices),
        num(row.median_vertices, 0),
        num(row.median_volumes, 0),
        f"{row.conflicting_pairs} of {row.pairs}",
        num(row.pair_check_us, 0),
    ]


VARIANTS: tuple[tuple[str, VolumeSettings], ...] = (
    ("defaults (2 m, 5 m, 5 s, 10 s)", VolumeSettings()),
    ("time uncertainty 0 s", VolumeSettings(time_uncertainty_s=0.0)),
    ("time uncertainty 2 s, stretches 5 s", VolumeSettings(time_uncertainty_s=2.0, max_volume_s=5)),
    ("position uncertainty 0 m", VolumeSettings(position_uncertainty_m=0.0)),
    ("stretches 30 s", VolumeSettings(max_volume_s=30.0)),
    ("2 segments per quarter circle", VolumeSettings(quarter_segments=2)),
)


def main(argv: Sequence[str] | None = None) -> int:
    """Plan the fleet, make its volumes under each variant, print the table."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.utm_volumes", description=__doc__)
    parser.add_argument("--missions", type=int, default=50)
    args = parser.parse_args(argv)
    motions, frame = fleet_motions(args.missions)
    hold = FleetConfig().hold_s
    print(
        f"F3548 volumes of the Hamburg 1 km2 fleet: {len(motions)} of {args.missions} missions "
        f"planned (seed {SEED}), flat at {CRUISE_HEIGHT_M:.0f} m, reach = radius + safety "
        f"distance. Each volume holds from its stretch's first instant minus the time "
        f"uncertainty to its last plus it; the last holds at the goal until arrival + "
        f"{hold:.0f} s. Flight Blender's box is held from departure to arrival + {hold:.0f} s.\n"
    )
    headers = [
        "settings",
        "ours 10^6 m2 s",
        "Flight Blender 10^6 m2 s",
        "ratio",
        "vertices max",
        "vertices median",
        "volumes median",
        "conflicting pairs",
        "first_conflict us (median)",
    ]
    rows = [_row(measure(label, motions, frame, s)) for label, s in VARIANTS]
    print("\n".join(table(headers, rows)))
    reach = motions[0].radius_m + motions[0].safety_distance_m
    print("\n".join(_why_lines(meetings(motions, VolumeSettings()), VolumeSettings(), reach)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
