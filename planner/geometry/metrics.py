"""Exact figures of a final polyline, measured against the polygons, not the grid."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL
from planner.core.types import LengthRule, Metrics
from planner.geometry.soft_zones import soft_lengths
from planner.geometry.world import World

__all__ = [
    "PathLengths",
    "SearchFacts",
    "measure",
    "path_lengths",
    "path_length",
    "polyline_length",
    "resample",
    "turn_angles_deg",
]


@numba.njit(**IEEE_KERNEL)
def polyline_length(points):
    """Total length of a polyline (N x 2 float array) in a kernel; see :func:`path_length`."""
    total = 0.0
    for i in range(points.shape[0] - 1):
        total += math.hypot(points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1])
    return total


def path_length(points: np.ndarray) -> float:
    """Total length of a polyline (m).

    >>> path_length(np.array([[0, 0], [3, 4], [3, 5]]))
    6.0
    """
    return (
        float(polyline_length(np.ascontiguousarray(points, dtype=float)))
        if len(points) > 1
        else 0.0
    )


def resample(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points at most ``spacing_m`` apart along a polyline, its vertices included.

    >>> resample(np.array([[0.0, 0.0], [2.0, 0.0]]), 0.5).tolist()
    [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0], [2.0, 0.0]]
    """
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return points.copy()
    steps = np.diff(points, axis=0)
    counts = np.maximum(1, np.ceil(np.hypot(*steps.T) / spacing_m).astype(np.int64))
    segment = np.repeat(np.arange(len(steps)), counts)
    fraction = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    fraction = fraction / counts[segment]
    inner = points[segment] + fraction[:, None] * steps[segment]
    return np.vstack([points[:1], inner])


def turn_angles_deg(points: np.ndarray) -> np.ndarray:
    """Heading change (degrees) at each interior vertex, zero-length segments skipped.

    >>> turn_angles_deg(np.array([[0, 0], [1, 0], [1, 1], [1, 1], [2, 2]])).round(1).tolist()
    [90.0, 45.0]
    """
    steps = np.diff(points, axis=0)
    steps = steps[np.hypot(*steps.T) > 1e-12]
    if len(steps) < 2:
        return np.zeros(0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    turns = np.abs((np.diff(headings) + np.pi) % (2 * np.pi) - np.pi)
    return np.degrees(turns)


@numba.njit(**IEEE_KERNEL)
def _pieces(points, spacing):
    """The middles and lengths of the pieces of :func:`resample` (the same values), in a kernel."""
    counts = np.empty(points.shape[0] - 1, dtype=np.int64)
    for i in range(points.shape[0] - 1):
        step = math.hypot(points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1])
        counts[i] = max(1, int(math.ceil(step / spacing)))
    middles = np.empty((counts.sum(), 2))
    lengths = np.empty(counts.sum())
    px, py = points[0, 0], points[0, 1]
    m = 0
    for i in range(points.shape[0] - 1):
        dx, dy = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        for k in range(1, counts[i] + 1):
            fraction = k / counts[i]
            x, y = points[i, 0] + fraction * dx, points[i, 1] + fraction * dy
            lengths[m] = math.hypot(x - px, y - py)
            middles[m, 0], middles[m, 1] = 0.5 * (x + px), 0.5 * (y + py)
            px, py = x, y
            m += 1
    return middles, lengths


def _clearance_profile(
    world: World, points: np.ndarray, spacing_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact clearance at the middle of each piece of the resampled path, and the piece lengths."""
    middles, pieces = _pieces(np.ascontiguousarray(points, dtype=float), float(spacing_m))
    return world.edges.path_distances(middles), pieces


@dataclass(frozen=True)
class PathLengths:
    """A polyline's exact length, its length inside soft zones and its weighted length (m)."""

    length_m: float
    soft_m: float
    weighted_m: float


def path_lengths(world: World, points: np.ndarray) -> PathLengths:
    """The exact lengths of a polyline in ``world``: the cheap part of :func:`measure`.

    >>> from planner.geometry.world import World
    >>> path_lengths(World.create([], (0, 0, 10, 10)), np.array([[0.0, 0.0], [3.0, 4.0]]))
    PathLengths(length_m=5.0, soft_m=0.0, weighted_m=5.0)
    """
    length = path_length(points)
    soft_m, soft_extra_m = soft_lengths(world.soft_zones, points)
    return PathLengths(length, soft_m, length + soft_extra_m)


@dataclass(frozen=True)
class SearchFacts:
    """What a plan's making cost and did, carried into its metrics.

    ``detours`` is (tried, kept) APF detours; ``length_rule`` whether the length rule acted.
    """

    planning_ms: float
    expanded_nodes: int
    detours: tuple[int, int] = (0, 0)
    length_rule: LengthRule = LengthRule.OFF


def measure(
    world: World,
    points: np.ndarray,
    speed_mps: float,
    facts: SearchFacts,
    *,
    danger_m: float = 6.0,
    sample_spacing_m: float = 0.5,
) -> Metrics:
    """The metrics of a polyline: exact length and minimum clearance (to the polygons' edges).

    The mean clearance and the share of length within ``danger_m`` are weighted by length over
    pieces of at most ``sample_spacing_m``, each at the exact clearance of its middle. The
    length inside the world's soft zones, and the weighted length, are exact (shapely).
    """
    lengths = path_lengths(world, points)
    length = lengths.length_m
    turns = turn_angles_deg(points)
    mean_clearance = min_clearance = math.inf
    danger_share = 0.0
    if length > 0 and world.obstacles:
        clearance, pieces = _clearance_profile(world, points, sample_spacing_m)
        mean_clearance = float((clearance * pieces).sum() / length)
        danger_share = float(pieces[clearance < danger_m].sum() / length)
        min_clearance = world.edges.polyline_distance(points, float(clearance.min()))
    elif world.obstacles:
        mean_clearance = min_clearance = float(world.outside_distances(points[:1])[0])
        danger_share = float(mean_clearance < danger_m)
    return Metrics(
        length_m=length,
        min_clearance_m=min_clearance,
        mean_clearance_m=mean_clearance,
        danger_share=danger_share,
        waypoint_count=len(points),
        max_turn_deg=float(turns.max()) if len(turns) else 0.0,
        flight_time_s=length / speed_mps,
        planning_ms=facts.planning_ms,
        expanded_nodes=facts.expanded_nodes,
        detours_tried=facts.detours[0],
        detours_kept=facts.detours[1],
        length_rule=facts.length_rule,
        soft_zone_length_m=lengths.soft_m,
        weighted_length_m=lengths.weighted_m,
    )
