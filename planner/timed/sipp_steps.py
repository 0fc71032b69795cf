"""One timed step of the SIPP search: its separation from the movers, its departure, its repulsion.

Movers are the lazily built pieces of :mod:`planner.timed.intervals` (position, velocity and span of
each straight piece of a track); a hold at ``a`` and the flight from ``a`` to ``b`` are checked
against them in closed form, piece by piece. The search's scalar settings travel as one float
array laid out by :func:`pack_params`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import HOT_KERNEL, INLINE
from planner.geometry.primitives import closest_approach
from planner.moving.pieces import mover_bit
from planner.problem.problem import PlanningProblem

__all__ = ["PARAMS", "depart", "pack_params", "repulsion"]

# params: speed, wait weight, can hover, repulsion gain, danger, deceleration, floor,
# retry step, retries, start x, start y, goal x, goal y, t0, latest arrival
P_SPEED, P_WAIT, P_HOVER, P_GAIN, P_DANGER, P_DECEL, P_FLOOR = 0, 1, 2, 3, 4, 5, 6
P_RETRY, P_RETRIES, P_SX, P_SY, P_GX, P_GY, P_T0, P_LATEST = 7, 8, 9, 10, 11, 12, 13, 14
PARAMS = 15


@numba.njit(**INLINE)
def _piece_margin(pieces, n, req, ax, ay, ta, ux, uy, t_from, t_to):
    """Smallest ``distance - req`` between piece ``n`` and the UAV at ``a + u (t - ta)``.

    Over ``[t_from, t_to]`` cut to the piece's span; ``inf`` where they do not overlap.
    """
    lo, hi = max(t_from, pieces[n, 1]), min(t_to, pieces[n, 2])
    if hi < lo:
        return np.inf
    wx, wy = pieces[n, 7], pieces[n, 8]
    rx = ax + ux * (lo - ta) - pieces[n, 3] - wx * (lo - pieces[n, 1])
    ry = ay + uy * (lo - ta) - pieces[n, 4] - wy * (lo - pieces[n, 1])
    return closest_approach(rx, ry, ux - wx, uy - wy, hi - lo)[0] - req


@numba.njit(**HOT_KERNEL)
def _clear(lazy, which, ax, ay, bx, by, t_from, t_depart, tau):
    """Whether holding at ``a`` over [t_from, t_depart] then flying to ``b`` keeps separation.

    Only movers whose bit is in ``which`` are checked (exactly, piece by piece); the hold only
    if ``t_from >= 0``.
    """
    pieces, piece_offsets, required = lazy[1], lazy[2], lazy[3]
    ux, uy = 0.0, 0.0
    if tau > 0:
        ux, uy = (bx - ax) / tau, (by - ay) / tau
    t_arrive = t_depart + tau
    hold = t_from >= 0 and t_depart > t_from
    for k in range(piece_offsets.shape[0] - 1):
        if (which & mover_bit(k)) == 0:
            continue
        req = required[k]
        for n in range(piece_offsets[k], piece_offsets[k + 1]):
            if pieces[n, 1] > t_arrive:
                break
            if hold and _piece_margin(pieces, n, req, ax, ay, t_from, 0.0, 0.0, t_from,
                                      t_depart) < 0:  # fmt: skip
                return False
            if _piece_margin(pieces, n, req, ax, ay, t_depart, ux, uy, t_depart, t_arrive) < 0:
                return False
    return True


@numba.njit(**HOT_KERNEL)
def repulsion(lazy, which, params, bx, by, ux, uy, t):
    """Velocity-aware repulsion at ``b`` at time ``t`` for velocity ``u`` (movers in ``which``)."""
    pieces, piece_offsets, required = lazy[1], lazy[2], lazy[3]
    gain, danger = params[P_GAIN], params[P_DANGER]
    total = 0.0
    for k in range(piece_offsets.shape[0] - 1):
        if (which & mover_bit(k)) == 0:
            continue
        n = piece_offsets[k]
        last = piece_offsets[k + 1]
        while n < last and pieces[n, 2] < t:
            n += 1
        if n == last or pieces[n, 1] > t:
            continue  # gone from the map (or not yet on it)
        wx, wy = pieces[n, 7], pieces[n, 8]
        dx = pieces[n, 3] + wx * (t - pieces[n, 1]) - bx
        dy = pieces[n, 4] + wy * (t - pieces[n, 1]) - by
        dist = math.hypot(dx, dy)
        gap = dist - required[k]
        if gap >= danger or dist == 0:
            continue
        closing = ((ux - wx) * dx + (uy - wy) * dy) / dist
        if closing <= 0:
            continue
        effective = max(gap - closing * closing / (2 * params[P_DECEL]), params[P_FLOOR])
        if effective < danger:
            total += gain * (1.0 / effective - 1.0 / danger)
    return total


@numba.njit(**HOT_KERNEL)
def depart(lazy, which, params, ax, ay, bx, by, t_hold, t_earliest, tau, latest, near_from,
            near_to):  # fmt: skip
    """The first safe departure at or after ``t_earliest`` (by retry steps), or -1.

    The hold from ``t_hold`` is checked too unless ``t_hold`` is negative. A flight that
    arrives before ``near_from`` or leaves after ``near_to`` (when the movers are near
    enough to matter) needs no check.
    """
    t_depart = t_earliest
    latest = min(latest, params[P_LATEST] - tau)
    for _ in range(int(params[P_RETRIES]) + 1):
        if t_depart > latest:
            return -1.0
        if which == 0 or t_depart > near_to or t_depart + tau < near_from:
            return t_depart
        if _clear(lazy, which, ax, ay, bx, by, t_hold, t_depart, tau):
            return t_depart
        if params[P_HOVER] == 0:
            return -1.0
        t_depart += params[P_RETRY]
    return -1.0


def pack_params(problem: PlanningProblem, t0_s: float) -> np.ndarray:
    """The kernel's scalar parameters in their fixed order, for a search departing at ``t0_s``."""
    uav, config = problem.uav, problem.config.time_aware
    params = np.empty(PARAMS)
    params[P_SPEED], params[P_HOVER] = uav.speed_mps, uav.can_hover
    params[P_WAIT] = config.wait_weight
    params[P_GAIN], params[P_DANGER] = config.repulsion_gain, config.danger_distance_m
    params[P_DECEL], params[P_FLOOR] = config.max_deceleration_mps2, config.repulsion_floor_m
    params[P_RETRY], params[P_RETRIES] = config.retry_step_s, config.max_retries
    params[P_SX], params[P_SY], params[P_GX], params[P_GY] = (*problem.start, *problem.goal)
    params[P_T0], params[P_LATEST] = t0_s, t0_s + config.horizon_s
    return params
