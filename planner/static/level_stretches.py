"""A plan of several level stretches flown one after another: its heights, times and metrics.

Each stretch is a horizontal plan at its level, measured on that level's map (so its
clearances are those from what reaches the level; what it flies over or under keeps the
vertical clearance). Between two stretches the UAV changes level straight up or down at the
point where one ends and the next begins; at the ends it climbs from the start's height and
descends to the goal's, as a plan at one level does (:mod:`planner.static.profile`). A
vertical leg is two waypoints at one position; a leg of no height is left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.timed_path import TimedPath
from planner.core.types import FlightLevel, LengthRule, Metrics, PlanResult, PlanStatus
from planner.geometry.metrics import turn_angles_deg
from planner.static.profile import LevelEnds

__all__ = ["Stretch", "joined"]


@dataclass(frozen=True)
class Stretch:
    """One level's part of a plan: its level (m above ground) and its measured plan there."""

    level_m: float
    result: PlanResult


def joined(stretches: Sequence[Stretch], ends: LevelEnds) -> PlanResult:
    """The stretches flown in order with the level changes between them, timed and measured.

    >>> from planner.core.vehicle import AltitudeConfig
    >>> def at(points, level):
    ...     path = TimedPath.flown(np.array(points, dtype=float), 4.0)
    ...     metrics = Metrics(path.end_s * 4.0, 2.0, 3.0, len(points), 0.0, path.end_s, 1.0, 5)
    ...     return Stretch(level, PlanResult(path, metrics, PlanStatus.REACHED, "astar"))
    >>> plan = joined([at([[0, 0], [12, 0]], 20.0), at([[12, 0], [24, 0]], 29.0)],
    ...               LevelEnds(0.0, 0.0, AltitudeConfig()))
    >>> plan.level.heights_m.tolist(), plan.path.times_s.round(3).tolist()
    ([0.0, 20.0, 20.0, 29.0, 29.0, 0.0], [0.0, 6.667, 9.667, 12.667, 15.667, 35.0])
    >>> plan.level.cruise_m, plan.level.changes, plan.metrics.length_m, plan.metrics.arrival_s
    (29.0, 1, 24.0, 35.0)
    """
    altitude = ends.altitude
    points: list[np.ndarray] = []
    heights: list[float] = []
    times: list[float] = []
    now_s, height = 0.0, ends.start_m
    for stretch in stretches:
        path = stretch.result.path
        if not points:  # the start, at its height
            points.append(path.points[0])
            heights.append(height)
            times.append(now_s)
        if stretch.level_m != height:
            now_s += altitude.vertical_s(height, stretch.level_m)
            height = stretch.level_m
            points.append(path.points[0])
            heights.append(height)
            times.append(now_s)
        flown = path.times_s[1:] - path.times_s[0] + now_s
        points.extend(path.points[1:])
        heights.extend([height] * len(flown))
        times.extend(flown.tolist())
        now_s = times[-1]
    if ends.goal_m != height:
        points.append(points[-1])
        heights.append(ends.goal_m)
        times.append(now_s + altitude.vertical_s(height, ends.goal_m))
    timed = TimedPath(np.array(points, dtype=float), np.array(times))
    return PlanResult(
        timed,
        _metrics(stretches, timed),
        PlanStatus.REACHED,
        stretches[0].result.algorithm,
        level=_level(stretches, np.array(heights), altitude_s=timed.end_s),
    )


def _level(stretches: Sequence[Stretch], heights: np.ndarray, altitude_s: float) -> FlightLevel:
    """The height profile: the highest level as the cruise, metres up and down, their seconds."""
    rises = np.diff(heights)
    horizontal_s = sum(s.result.metrics.flight_time_s for s in stretches)
    return FlightLevel(
        max(s.level_m for s in stretches),
        heights,
        float(rises[rises > 0].sum()),
        float(-rises[rises < 0].sum()),
        altitude_s - horizontal_s,
        changes=len(stretches) - 1,
    )


def _metrics(stretches: Sequence[Stretch], timed: TimedPath) -> Metrics:
    """The stretches' metrics together: sums, the least clearance, means weighed by length."""
    parts = [s.result.metrics for s in stretches]
    length = sum(m.length_m for m in parts)
    weights = [m.length_m / length if length > 0 else 1.0 / len(parts) for m in parts]
    turns = turn_angles_deg(timed.points)  # the vertical legs' zero-length segments skipped
    rules = [m.length_rule for m in parts if m.length_rule is not LengthRule.OFF]
    return replace(
        parts[0],
        length_m=length,
        min_clearance_m=min(m.min_clearance_m for m in parts),
        mean_clearance_m=sum(w * m.mean_clearance_m for w, m in zip(weights, parts, strict=True)),
        danger_share=sum(w * m.danger_share for w, m in zip(weights, parts, strict=True)),
        waypoint_count=len(timed.points),
        max_turn_deg=float(turns.max()) if len(turns) else 0.0,
        flight_time_s=timed.end_s,
        arrival_s=timed.end_s,
        expanded_nodes=sum(m.expanded_nodes for m in parts),
        detours_tried=sum(m.detours_tried for m in parts),
        detours_kept=sum(m.detours_kept for m in parts),
        length_rule=rules[0] if rules else parts[0].length_rule,
        soft_zone_length_m=sum(m.soft_zone_length_m for m in parts),
        weighted_length_m=sum(m.weighted_length_m for m in parts),
    )
