"""Any-angle shortcutting of a polyline over the clearance field, keeping each stretch's clearance.

A shortcut replaces a run of segments by one straight segment. It is taken only when the new
segment keeps the clearance of the stretch it replaces (the smallest guaranteed clearance of
those segments, capped at ``cap_m``) and never less than ``floor_m`` (the required clearance): a
path that keeps 3 m where the streets allow it keeps 3 m there, even if it must come down to
1.5 m in one narrow passage. With ``keep="bottleneck"`` every shortcut may come down to the
path's single smallest clearance instead (the older, shorter and less clear rule; for ablations).

On a map with soft zones a shortcut must also not raise the weighted length of the stretch it
replaces (length plus weight times length inside the zones): both are read on the map's weight
grid, the new segment's as the clearance checks read their field, sample by sample
(:func:`planner.geometry.soft_zones.segment_weighted_length`), the stretch's as the sum of its
segments' read the same way. So a shortcut never cuts into a zone the search went round; on a
map without soft zones nothing is read and the shortcuts are those of before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from planner.core.deadline import Deadline
from planner.core.jit import IEEE_KERNEL
from planner.geometry.sampling import segment_clearance, segment_clearance_below, segment_keeps
from planner.geometry.soft_zones import path_weighted_lengths, segment_weighted_length
from planner.problem.maps import PlanningMap
from planner.static.exact import (
    exact_segment_clearances,
    scratch_for,
    segment_distance_below,
)

__all__ = ["ShortcutRules", "SmoothingResult", "segment_clearances", "shortcut", "stretch_floors"]

_CHECKS_PER_CHUNK = 2_000  # segment checks between two deadline checks
_WEIGHTED_TOLERANCE_M = 1e-9  # a shortcut this much dearer than its stretch is as dear


@dataclass(frozen=True)
class ShortcutRules:
    """What the shortcuts of one path must keep (metres; see :func:`shortcut`).

    ``floor_m`` is never given up (the required clearance); ``cap_m`` caps what a stretch must
    keep (the danger distance); a shortcut may come ``slack_m`` below the stretch's clearance;
    ``keep`` is ``"stretch"`` (each its own) or ``"bottleneck"`` (the path's smallest);
    ``margin_keep`` (0 to 1) is the share of each stretch's exact margin kept.
    """

    floor_m: float
    cap_m: float = np.inf
    keep: str = "stretch"
    slack_m: float = 0.0
    margin_keep: float = 0.0


@dataclass(frozen=True)
class SmoothingResult:
    """The shortened polyline, what each of its segments had to keep (m), whether it changed.

    ``floors_m[i]`` is the clearance segment ``i`` was checked to keep: the smallest of what
    the stretches it replaced had to keep (see :func:`shortcut`).
    """

    points: np.ndarray
    changed: bool
    floors_m: np.ndarray


@numba.njit(**IEEE_KERNEL)
def _segment_clearances(field, blocks, min_x, min_y, res, points, cap):
    """Guaranteed clearance of each segment of a polyline, capped at ``cap``."""
    out = np.empty(points.shape[0] - 1)
    for i in range(points.shape[0] - 1):
        ax, ay, bx, by = points[i, 0], points[i, 1], points[i + 1, 0], points[i + 1, 1]
        if cap == np.inf:
            out[i] = segment_clearance(field, min_x, min_y, res, ax, ay, bx, by, -np.inf)
        else:
            out[i] = segment_clearance_below(field, blocks, min_x, min_y, res, ax, ay, bx, by, cap)
    return out


@numba.njit(**IEEE_KERNEL)
def _shortcut(field, blocks, min_x, min_y, res, points, needed, state, kept, floors, budget,
              index, scratch, exact, soft, costs, use_soft):  # fmt: skip
    """Greedy line-of-sight shortcutting from ``state = (anchor, kept count)``, ``budget`` checks.

    ``needed[i]`` is what segment ``i`` must keep; a shortcut over segments ``a..b`` must keep
    ``min(needed[a..b])``, which goes to ``floors`` for the kept segment. Each check is
    :func:`planner.geometry.sampling.segment_keeps` (``blocks`` is the field's block minimum);
    with ``exact``, one that it fails is checked again on the edges (``index``), exactly. With
    ``use_soft`` a shortcut must also cost no more on the weight grid ``soft`` (weights and
    frame) than the stretch it replaces (``costs``: the segments' weighted lengths, summed up to
    each point).
    """
    n = points.shape[0]
    anchor, count = state[0], state[1]
    checks = 0
    while anchor < n - 1 and checks < budget:
        reach = anchor + 1
        floor = needed[anchor]
        while reach + 1 < n:
            threshold = min(floor, needed[reach])
            keeps = segment_keeps(
                field, blocks, min_x, min_y, res,
                points[anchor, 0], points[anchor, 1],
                points[reach + 1, 0], points[reach + 1, 1], threshold,
            )  # fmt: skip
            checks += 1
            if not keeps and exact:
                keeps = segment_distance_below(
                    index, points[anchor, 0], points[anchor, 1],
                    points[reach + 1, 0], points[reach + 1, 1], threshold, scratch,
                ) >= threshold  # fmt: skip
            if keeps and use_soft:
                weights, soft_x, soft_y, soft_res = soft
                new = segment_weighted_length(
                    weights, soft_x, soft_y, soft_res,
                    points[anchor, 0], points[anchor, 1],
                    points[reach + 1, 0], points[reach + 1, 1],
                )  # fmt: skip
                keeps = new <= costs[reach + 1] - costs[anchor] + _WEIGHTED_TOLERANCE_M
            if not keeps:
                break
            floor = threshold
            reach += 1
        kept[count] = reach
        floors[count - 1] = floor
        count += 1
        anchor = reach
    state[0], state[1] = anchor, count


def segment_clearances(city: PlanningMap, points: np.ndarray, cap_m: float = np.inf) -> np.ndarray:
    """Guaranteed clearance (m) of each segment of a polyline, one value per segment.

    With ``cap_m`` each value is ``min(clearance, cap_m)``, exactly, at a small part of the
    cost where the segments keep ``cap_m``.

    >>> from planner.problem.map_build import build_map
    >>> city = build_map([[(4, 0), (6, 0), (6, 4), (4, 4)]], bounds=(0, 0, 10, 10))
    >>> segment_clearances(city, np.array([[0.5, 8.5], [9.5, 8.5]])).round(1).tolist()
    [3.9]
    >>> segment_clearances(city, np.array([[0.5, 8.5], [9.5, 8.5]]), 2.0).tolist()
    [2.0]
    """
    points = np.ascontiguousarray(points, dtype=float)
    return _segment_clearances(*city.clearance_arrays, points, float(cap_m))


def stretch_floors(city: PlanningMap, points: np.ndarray, rules: ShortcutRules) -> np.ndarray:
    """What each segment of ``points`` must keep: its clearance capped, less slack, >= floor.

    The clearance is the grid field's lower bound, less ``rules.slack_m``: up to a cell and a
    half below what the segment really has. ``rules.margin_keep`` (0 to 1) takes that share of
    the way up to the exact clearance (the polygons' edges, :mod:`planner.static.exact`,
    capped, no slack): 1 keeps each stretch's exact margin up to the cap.
    """
    floor_m, cap_m, slack_m = rules.floor_m, rules.cap_m, rules.slack_m
    keep, margin_keep = rules.keep, rules.margin_keep
    own = segment_clearances(city, points, cap_m)  # only min(own, cap) counts below
    if keep == "bottleneck":
        own = np.full_like(own, own.min())
    cautious = np.minimum(own, cap_m) - slack_m
    if margin_keep > 0:
        exact = exact_segment_clearances(city.world.edges, points, cap_m)
        if keep == "bottleneck":
            exact = np.full_like(exact, exact.min())
        cautious += margin_keep * (exact - cautious)
    return np.maximum(cautious, floor_m)


def shortcut(
    city: PlanningMap,
    points: np.ndarray,
    rules: ShortcutRules,
    deadline: Deadline | None = None,
) -> SmoothingResult:
    """Replace runs of points by straight segments that keep their stretch's clearance.

    Clearance is the field's guaranteed lower bound, so the real clearance is never smaller.
    ``rules.floor_m`` is never given up; ``rules.cap_m`` caps what a stretch must keep (the
    danger distance); a shortcut may come ``rules.slack_m`` below the stretch's clearance
    (never below the floor), which straightens the half-cell wiggles of a grid path that
    follows a ridge of the potential. With ``rules.margin_keep`` above 0 the stretches keep
    more of their exact clearance (:func:`stretch_floors`; 1: all of it, up to the cap, not the
    field's cautious value of it), and a shortcut the field cannot prove is checked again on the
    polygons' edges, exactly. Where the map has soft zones, a shortcut must not raise the
    weighted length of its stretch (module docstring).

    >>> from planner.problem.map_build import build_map
    >>> city = build_map([], bounds=(0, 0, 10, 10))
    >>> zigzag = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 1.5], [3.5, 2.5], [9.5, 2.5]])
    >>> shortcut(city, zigzag, ShortcutRules(1.1)).points.tolist()
    [[0.5, 0.5], [9.5, 2.5]]
    """
    if len(points) < 3:
        floors = np.full(max(len(points) - 1, 0), float(rules.floor_m))
        return SmoothingResult(points, False, floors)
    deadline = deadline or Deadline.never()
    points = np.ascontiguousarray(points, dtype=float)
    needed = stretch_floors(city, points, rules)
    index, scratch = city.world.edges, scratch_for(city.world.edges, points)
    kept = np.zeros(len(points), dtype=np.int64)
    floors = np.zeros(len(points) - 1)
    state = np.array([0, 1], dtype=np.int64)
    soft, use_soft = city.soft_arrays, city.has_soft_zones
    costs = _summed_costs(soft, points) if use_soft else np.zeros(1)
    while state[0] < len(points) - 1:
        deadline.check("shortcutting")
        _shortcut(
            *city.clearance_arrays,
            points,
            needed,
            state,
            kept,
            floors,
            budget=_CHECKS_PER_CHUNK,
            index=index.kernel_arrays,
            scratch=scratch,
            exact=rules.margin_keep > 0,
            soft=soft,
            costs=costs,
            use_soft=use_soft,
        )
    kept = kept[: state[1]]
    return SmoothingResult(points[kept], len(kept) < len(points), floors[: len(kept) - 1])


def _summed_costs(soft: tuple[np.ndarray, float, float, float], points: np.ndarray) -> np.ndarray:
    """The weighted length of ``points`` from its first point up to each point (N values)."""
    return np.concatenate([[0.0], np.cumsum(path_weighted_lengths(*soft, points))])
