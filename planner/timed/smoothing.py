"""Shortcuts of a timed path that keep its static clearance and its separation from movers.

Greedy line of sight, as :mod:`planner.static.smoothing` does for static paths (the same rule: a
shortcut keeps the clearance of the stretch it replaces, capped at ``cap_m`` and never below
``floor_m``), but a shortcut from point ``i`` to ``j`` is a timed segment: it is taken only if
it keeps that clearance (the field's guaranteed bound) and a timing keeps the separation from
every mover, checked exactly (:func:`planner.moving.movers.path_margin`). A UAV that can hover keeps
the rest of its schedule (it arrives early at ``j`` and waits, or waits at ``i`` and arrives on
time), so only the new piece is checked; a last pass then drops each wait whose removal (the
rest of the path earlier) keeps the separation. Otherwise the rest moves earlier by the time
saved and is checked whole. Every accepted state of the path is valid, so the result is too.
On a map with soft zones a shortcut must also not raise the weighted length of the stretch it
replaces, read on the map's weight grid as the static shortcuts read it
(:func:`planner.geometry.soft_zones.segment_weighted_length`; a wait adds none); on a map
without them nothing is read.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import KERNEL
from planner.core.timed_path import TimedPath
from planner.geometry.sampling import segment_clearance
from planner.geometry.soft_zones import segment_weighted_length
from planner.moving.movers import MoverPack, path_margin
from planner.problem.problem import PlanningProblem
from planner.static.smoothing import segment_clearances

__all__ = ["drop_straight", "timed_shortcut"]

_ANCHORS_PER_CHUNK = 64  # anchors shortcut between two deadline checks
_WEIGHTED_TOLERANCE_M = 1e-9  # a shortcut this much dearer than its stretch is as dear


def drop_straight(path: TimedPath) -> TimedPath:
    """Drop interior points where the path goes straight on at one speed (waits are kept).

    >>> p = np.array([[0.0, 0], [1, 0], [2, 0], [2, 0], [3, 0]])
    >>> drop_straight(TimedPath(p, np.array([0.0, 1, 2, 5, 6]))).times_s.tolist()
    [0.0, 2.0, 5.0, 6.0]
    """
    points, times = path.points, path.times_s
    if len(points) < 3:
        return path
    steps = np.diff(points, axis=0)
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    dot = (steps[:-1] * steps[1:]).sum(axis=1)
    spans = np.diff(times)
    lengths = np.hypot(*steps.T)
    speeds = np.divide(lengths, spans, out=np.zeros_like(lengths), where=spans > 0)
    straight = (np.abs(cross) <= 1e-9) & (dot > 0) & np.isclose(speeds[:-1], speeds[1:])
    keep = np.concatenate([[True], ~straight, [True]])
    return TimedPath(points[keep], times[keep])


def _compress_waits(movers: MoverPack, path: TimedPath) -> TimedPath:
    """Drop each wait whose removal (the rest of the path earlier) keeps the separation."""
    points, times = path.points, path.times_s
    i = 0
    while i < len(points) - 1:
        wait = times[i + 1] - times[i]
        same = points[i, 0] == points[i + 1, 0] and points[i, 1] == points[i + 1, 1]
        if wait > 0 and same:
            moved = np.concatenate([times[: i + 1], times[i + 2 :] - wait])
            kept = np.delete(points, i + 1, axis=0)
            if movers.keeps(TimedPath(kept[i:], moved[i:])):
                points, times = kept, moved
                continue
        i += 1
    return TimedPath(points, times)


@numba.njit(**KERNEL)
def _margin_ok(movers, has_movers, path_t, path_xy):
    """Whether the timed polyline keeps every mover's separation (exact)."""
    if not has_movers:
        return True
    times, positions, offsets, velocities, required = movers
    margin, _, _ = path_margin(
        times, positions, offsets, velocities, required, path_t, path_xy, 0, path_t.shape[0] - 1
    )
    return margin >= 0


@numba.njit(**KERNEL)
def _piece(kind, ax, ay, bx, by, t_i, t_j, fly):
    """The timed piece of a shortcut of kind 0, 1 or 2: (times, points).

    0: fly at once (2 points); 1: arrive early and wait at the far end; 2: wait at the near
    end and arrive on time (3 points each).
    """
    count = 2 if kind == 0 else 3
    piece_t, piece_p = np.empty(count), np.empty((count, 2))
    piece_t[0], piece_p[0, 0], piece_p[0, 1] = t_i, ax, ay
    piece_p[count - 1, 0], piece_p[count - 1, 1] = bx, by
    if kind == 0:
        piece_t[1] = t_i + fly
    elif kind == 1:
        piece_t[1], piece_t[2] = t_i + fly, t_j
        piece_p[1, 0], piece_p[1, 1] = bx, by
    else:
        piece_t[1], piece_t[2] = t_j - fly, t_j
        piece_p[1, 0], piece_p[1, 1] = ax, ay
    return piece_t, piece_p


@numba.njit(**KERNEL)
def _with_rest(piece_t, piece_p, times, points, j, shift):
    """The piece, then the path after point ``j`` moved ``shift`` earlier."""
    rest = points.shape[0] - j - 1
    count = piece_t.shape[0]
    out_t, out_p = np.empty(count + rest), np.empty((count + rest, 2))
    out_t[:count], out_p[:count] = piece_t, piece_p
    out_t[count:], out_p[count:] = times[j + 1 :] - shift, points[j + 1 :]
    return out_t, out_p


@numba.njit(**KERNEL)
def _longest_shortcut(field, geometry, points, times, needed, anchor, movers, has_movers,
                      speed_mps, hover, soft, use_soft):  # fmt: skip
    """The farthest valid shortcut from ``anchor``: (j, piece kind, shift, kept m), j -1 if none.

    Greedy: it goes on while each next point can be reached by a segment that keeps the
    clearance and a timing that keeps the separation, and stops at the first that cannot.
    With ``hover`` the rest keeps its times (arrive early and wait, or wait and go), which
    needs only the piece checked; else the rest moves earlier by the time saved (checked
    whole). With ``use_soft`` the shortcut must cost no more on the weight grid ``soft``
    (weights and frame) than the stretch it replaces.
    """
    min_x, min_y, res = geometry
    weights, soft_x, soft_y, soft_res = soft
    best_j, best_kind, best_shift, best_m = -1, -1, 0.0, 0.0
    threshold_m = needed[anchor]
    ax, ay, t_i = points[anchor, 0], points[anchor, 1], times[anchor]
    stretch_w = 0.0  # the weighted length of the stretch from the anchor to point j
    for j in range(anchor + 2, points.shape[0]):
        threshold_m = min(threshold_m, needed[j - 1])
        bx, by, t_j = points[j, 0], points[j, 1], times[j]
        if segment_clearance(field, min_x, min_y, res, ax, ay, bx, by, threshold_m) < threshold_m:
            break
        if use_soft:
            first = anchor + 1 if j == anchor + 2 else j  # the segments not summed yet
            for k in range(first, j + 1):
                stretch_w += segment_weighted_length(
                    weights, soft_x, soft_y, soft_res,
                    points[k - 1, 0], points[k - 1, 1], points[k, 0], points[k, 1],
                )  # fmt: skip
            new_w = segment_weighted_length(weights, soft_x, soft_y, soft_res, ax, ay, bx, by)
            if new_w > stretch_w + _WEIGHTED_TOLERANCE_M:
                break
        fly = math.hypot(bx - ax, by - ay) / speed_mps
        saved = t_j - t_i - fly
        found, shift = -1, 0.0
        if not hover or saved <= 1e-9:
            piece_t, piece_p = _piece(0, ax, ay, bx, by, t_i, t_j, fly)
            shift = saved
            if shift > 0:  # the rest moves earlier: checked whole
                piece_t, piece_p = _with_rest(piece_t, piece_p, times, points, j, shift)
            if _margin_ok(movers, has_movers, piece_t, piece_p):
                found = 0
        else:
            for kind in (1, 2):
                piece_t, piece_p = _piece(kind, ax, ay, bx, by, t_i, t_j, fly)
                if _margin_ok(movers, has_movers, piece_t, piece_p):
                    found = kind
                    break
        if found < 0:
            break
        best_j, best_kind, best_shift, best_m = j, found, shift, threshold_m
    return best_j, best_kind, best_shift, best_m


@numba.njit(**KERNEL)
def _shortcut_run(field, geometry, points, times, needed, anchor, movers, has_movers,
                  speed_mps, hover, budget, soft, use_soft):  # fmt: skip
    """Take the longest shortcut from each anchor on, at most ``budget`` anchors.

    Returns the path (points, times), what each segment must keep, and the next anchor.
    """
    for _ in range(budget):
        if anchor >= points.shape[0] - 2:
            break
        end, kind, shift, kept_m = _longest_shortcut(
            field, geometry, points, times, needed, anchor, movers, has_movers, speed_mps, hover,
            soft, use_soft,
        )  # fmt: skip
        if end < 0:
            anchor += 1
            continue
        ax, ay, bx, by = points[anchor, 0], points[anchor, 1], points[end, 0], points[end, 1]
        fly = math.hypot(bx - ax, by - ay) / speed_mps
        piece_t, piece_p = _piece(kind, ax, ay, bx, by, times[anchor], times[end], fly)
        new_t, new_p = _with_rest(piece_t, piece_p, times, points, end, shift)
        count = anchor + new_t.shape[0]
        joined_t, joined_p = np.empty(count), np.empty((count, 2))
        joined_t[:anchor], joined_p[:anchor] = times[:anchor], points[:anchor]
        joined_t[anchor:], joined_p[anchor:] = new_t, new_p
        piece = piece_t.shape[0]
        # the piece's segments keep what the stretch they replace needed
        kept = np.empty(anchor + piece - 1 + needed.shape[0] - end)
        kept[:anchor], kept[anchor : anchor + piece - 1] = needed[:anchor], kept_m
        kept[anchor + piece - 1 :] = needed[end:]
        points, times, needed = joined_p, joined_t, kept
        anchor += piece - 1
    return points, times, needed, anchor


def timed_shortcut(problem: PlanningProblem, movers: MoverPack, path: TimedPath) -> TimedPath:
    """Shorten a valid timed path by shortcuts that stay valid.

    Each shortcut keeps the clearance of the stretch it replaces, at least the required
    clearance and at most ``config.shortcut_keeps_at_most_m`` (``config.shortcut_keeps``:
    ``"stretch"`` or ``"bottleneck"`` as in :func:`planner.static.smoothing.shortcut`), and the
    separation from ``movers``; the vehicle's speed and hovering are the problem's. On a map
    with soft zones a shortcut does not raise the weighted length (module docstring).
    """
    city, config, uav = problem.city, problem.config, problem.uav
    points, times = np.array(path.points, dtype=float), np.array(path.times_s, dtype=float)
    if len(points) < 3:
        return TimedPath(points, times)
    own = segment_clearances(city, points)
    if config.shortcut_keeps == "bottleneck":
        own = np.full_like(own, own.min())
    needed = np.maximum(np.minimum(own, config.shortcut_keeps_at_most_m), uav.required_clearance_m)
    hover = uav.can_hover and movers.count > 0
    grid = city.grid
    geometry = grid.frame
    anchor = 0
    while anchor < len(points) - 2:
        problem.deadline.check("timed smoothing")
        points, times, needed, anchor = _shortcut_run(
            city.clearance_m,
            geometry,
            points,
            times,
            needed,
            anchor,
            movers=movers.arrays(),
            has_movers=movers.count > 0,
            speed_mps=uav.speed_mps,
            hover=hover,
            budget=_ANCHORS_PER_CHUNK,
            soft=city.soft_arrays,
            use_soft=city.has_soft_zones,
        )
    if uav.can_hover and movers.count:
        problem.deadline.check("timed smoothing")
        return _compress_waits(movers, TimedPath(points, times))
    return TimedPath(points, times)
