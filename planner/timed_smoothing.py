"""Shortcuts of a timed path that keep its static clearance and its separation from movers.

Greedy line of sight, as :mod:`planner.smoothing` does for static paths (the same rule: a
shortcut keeps the clearance of the stretch it replaces, capped at ``cap_m`` and never below
``floor_m``), but a shortcut from point ``i`` to ``j`` is a timed segment: it is taken only if
it keeps that clearance (the field's guaranteed bound) and a timing keeps the separation from
every mover, checked exactly (:func:`planner.movers.path_margin`). A UAV that can hover keeps
the rest of its schedule (it arrives early at ``j`` and waits, or waits at ``i`` and arrives on
time), so only the new piece is checked; a last pass then drops each wait whose removal (the
rest of the path earlier) keeps the separation. Otherwise the rest moves earlier by the time
saved and is checked whole. Every accepted state of the path is valid, so the result is too.
"""

from __future__ import annotations

import numpy as np

from planner.deadline import Deadline
from planner.maps import PlanningMap
from planner.movers import MoverPack, path_margin
from planner.sampling import segment_clearance
from planner.smoothing import segment_clearances

__all__ = ["drop_straight", "timed_shortcut"]


def drop_straight(points: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop interior points where the path goes straight on at one speed (waits are kept).

    >>> p = np.array([[0.0, 0], [1, 0], [2, 0], [2, 0], [3, 0]])
    >>> drop_straight(p, np.array([0.0, 1, 2, 5, 6]))[1].tolist()
    [0.0, 2.0, 5.0, 6.0]
    """
    if len(points) < 3:
        return points, times
    steps = np.diff(points, axis=0)
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    dot = (steps[:-1] * steps[1:]).sum(axis=1)
    spans = np.diff(times)
    lengths = np.hypot(*steps.T)
    speeds = np.divide(lengths, spans, out=np.zeros_like(lengths), where=spans > 0)
    straight = (np.abs(cross) <= 1e-9) & (dot > 0) & np.isclose(speeds[:-1], speeds[1:])
    keep = np.concatenate([[True], ~straight, [True]])
    return points[keep], times[keep]


def _safe(movers: MoverPack, times: np.ndarray, points: np.ndarray) -> bool:
    if movers.count == 0:
        return True
    margin, _, _ = path_margin(*movers.arrays(), times, points, 0, len(times) - 1)
    return bool(margin >= 0)


def _timings(points: np.ndarray, times: np.ndarray, i: int, j: int, speed_mps: float, hover: bool):
    """Candidate timed pieces for the shortcut i -> j: (piece times, piece points, shift).

    With ``hover`` the rest keeps its times (arrive early and wait, or wait and go), which
    needs only the piece checked; else the rest moves earlier by the time saved.
    """
    fly = float(np.hypot(*(points[j] - points[i]))) / speed_mps
    saved = times[j] - times[i] - fly
    if not hover or saved <= 1e-9:
        yield np.array([times[i], times[i] + fly]), points[[i, j]], saved
        return
    yield np.array([times[i], times[i] + fly, times[j]]), points[[i, j, j]], 0.0
    yield np.array([times[i], times[j] - fly, times[j]]), points[[i, i, j]], 0.0


def _compress_waits(
    movers: MoverPack, points: np.ndarray, times: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Drop each wait whose removal (the rest of the path earlier) keeps the separation."""
    i = 0
    while i < len(points) - 1:
        wait = times[i + 1] - times[i]
        if wait > 0 and np.array_equal(points[i], points[i + 1]):
            moved = np.concatenate([times[: i + 1], times[i + 2 :] - wait])
            kept = np.delete(points, i + 1, axis=0)
            if _safe(movers, moved[i:], kept[i:]):
                points, times = kept, moved
                continue
        i += 1
    return points, times


def timed_shortcut(
    city: PlanningMap,
    points: np.ndarray,
    times: np.ndarray,
    *,
    floor_m: float,
    cap_m: float,
    keep: str,
    movers: MoverPack,
    speed_mps: float,
    can_hover: bool,
    deadline: Deadline,
) -> tuple[np.ndarray, np.ndarray]:
    """Shorten a valid timed path by shortcuts that stay valid; returns (points, times).

    ``keep`` is ``"stretch"`` or ``"bottleneck"`` as in :func:`planner.smoothing.shortcut`.
    """
    grid = city.grid
    points, times = np.array(points, dtype=float), np.array(times, dtype=float)
    if len(points) < 3:
        return points, times
    own = segment_clearances(city, points)
    if keep == "bottleneck":
        own = np.full_like(own, own.min())
    needed = np.maximum(np.minimum(own, cap_m), floor_m)
    anchor = 0
    while anchor < len(points) - 2:
        deadline.check("timed smoothing")
        best = None
        threshold_m = needed[anchor]
        for j in range(anchor + 2, len(points)):
            threshold_m = min(threshold_m, needed[j - 1])
            a, b = points[anchor], points[j]
            bound = segment_clearance(
                city.clearance_m, grid.min_x, grid.min_y, grid.resolution_m,
                a[0], a[1], b[0], b[1], threshold_m,
            )  # fmt: skip
            if bound < threshold_m:
                break
            found = None
            hover = can_hover and movers.count > 0
            for piece_t, piece_p, shift in _timings(points, times, anchor, j, speed_mps, hover):
                cand_t = np.concatenate([piece_t, times[j + 1 :] - shift])
                cand_p = np.vstack([piece_p, points[j + 1 :]])
                checked = len(cand_t) if shift > 0 else len(piece_t)  # else the rest is as it was
                if _safe(movers, cand_t[:checked], cand_p[:checked]):
                    found = (cand_t, cand_p, len(piece_t), j, threshold_m)
                    break
            if found is None:
                break
            best = found
        if best is None:
            anchor += 1
            continue
        points = np.vstack([points[:anchor], best[1]])
        times = np.concatenate([times[:anchor], best[0]])
        piece, end, kept_m = best[2], best[3], best[4]
        # the piece's segments keep what the stretch they replace needed
        needed = np.concatenate([needed[:anchor], np.full(piece - 1, kept_m), needed[end:]])
        anchor += piece - 1
    if can_hover and movers.count:
        deadline.check("timed smoothing")
        points, times = _compress_waits(movers, points, times)
    return points, times
