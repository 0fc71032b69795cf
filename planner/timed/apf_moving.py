"""Reactive APF among moving obstacles: the velocity-aware repulsion of Ge and Cui (2002).

The UAV moves in steps of ``step_m`` at its cruise speed, so step ``i`` ends at time
``t0 + i * step_m / speed``. Forces at ``p`` and time ``t``: the attraction and static
repulsion of :mod:`planner.static.apf`; and for each mover closing in (relative speed
``v_ro = (v_uav - v_obs) . n > 0`` along the unit vector ``n`` from the UAV to it) whose gap
``g`` beyond the required separation, less the braking distance ``v_ro^2 / 2 a_max``, is within
the danger distance ``rho``: a push away from it of ``eta (1 + v_ro / a_max) / g'^2`` and a
push along the perpendicular part of the relative velocity of
``eta v_ro v_perp / (g a_max g'^2)`` (which steers round it; to the right when nearly
head-on), both scaled by
``|T - p|^n`` like the static repulsion. The run is bounded; it stops where a step would
break the static clearance. Separation is not guaranteed here: callers check the result
exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL
from planner.core.timed_path import TimedPath
from planner.core.types import PlanStatus
from planner.geometry.sampling import guaranteed_clearance
from planner.moving.movers import MoverPack, mover_at
from planner.problem.problem import PlanningProblem
from planner.static.apf import static_force

__all__ = ["MovingAPFRun", "apf_among_movers"]

_STATUSES = (
    PlanStatus.REACHED,
    PlanStatus.LOCAL_MINIMUM,
    PlanStatus.ITERATION_LIMIT,
    PlanStatus.COLLISION,
)


_HEAD_ON = 0.25  # below this ratio of perpendicular to closing speed, steer right


@dataclass(frozen=True)
class MovingAPFRun:
    """The timed path flown and how the run ended."""

    path: TimedPath
    status: PlanStatus


@numba.njit(**IEEE_KERNEL)
def _dynamic_force(movers, k, px, py, ux, uy, t, dist_n, eta, rho, a_max, floor):
    times, positions, offsets, velocities, required = movers
    mx, my, wx, wy = mover_at(times, positions, offsets, velocities, k, t)
    dx, dy = mx - px, my - py
    d = math.hypot(dx, dy)
    if d == 0:
        return 0.0, 0.0
    nx, ny = dx / d, dy / d
    rx, ry = ux - wx, uy - wy
    v_ro = rx * nx + ry * ny
    gap = d - required[k]
    if v_ro <= 0 or gap >= rho + v_ro * v_ro / (2 * a_max):
        return 0.0, 0.0
    effective = max(gap - v_ro * v_ro / (2 * a_max), floor)
    if effective >= rho:
        return 0.0, 0.0
    gap = max(gap, floor)
    away = eta * (1 + v_ro / a_max) / (effective * effective) * dist_n
    px_, py_ = rx - v_ro * nx, ry - v_ro * ny  # the perpendicular part of the relative velocity
    v_perp = math.hypot(px_, py_)
    if v_perp > _HEAD_ON * v_ro:
        sx, sy = px_ / v_perp, py_ / v_perp
    else:  # (nearly) head-on: no side to prefer, so keep right
        sx, sy, v_perp = ny, -nx, _HEAD_ON * v_ro
    side = eta * v_ro * v_perp / (gap * a_max * effective * effective) * dist_n
    return -away * nx + side * sx, -away * ny + side * sy


@numba.njit(**IEEE_KERNEL)
def _descend(field, geometry, movers, start, t0, target, gains, required, speed, limit, out):
    """Fill ``out`` with the visited points; returns (count, status code)."""
    min_x, min_y, res = geometry
    n, step = gains[3], gains[4]
    eta, rho_m, a_max, floor = gains[5], gains[6], gains[7], gains[8]
    px, py, tx, ty = start[0], start[1], target[0], target[1]
    out[0, 0], out[0, 1] = px, py
    dist0 = math.hypot(tx - px, ty - py)
    ux, uy = (tx - px) / dist0 * speed, (ty - py) / dist0 * speed
    count = 1
    best, best_at = dist0, 0
    for it in range(limit):
        dx, dy = tx - px, ty - py
        dist = math.hypot(dx, dy)
        if dist <= step:
            out[count, 0], out[count, 1] = tx, ty
            return count + 1, 0
        fx, fy = static_force(field, min_x, min_y, res, px, py, tx, ty, gains)
        t = t0 + it * step / speed
        for k in range(movers[2].shape[0] - 1):
            mfx, mfy = _dynamic_force(
                movers, k, px, py, ux, uy, t, dist**n, eta, rho_m, a_max, floor
            )
            fx += mfx
            fy += mfy
        norm = math.hypot(fx, fy)
        if norm < 1e-12:
            return count, 1
        nx, ny = px + step * fx / norm, py + step * fy / norm
        if guaranteed_clearance(field, min_x, min_y, res, nx, ny) - 0.5 * step < required:
            return count, 3
        ux, uy = (nx - px) / step * speed, (ny - py) / step * speed
        px, py = nx, ny
        out[count, 0], out[count, 1] = px, py
        count += 1
        left = math.hypot(tx - px, ty - py)
        if left < best - 0.5 * step:
            best, best_at = left, it
        elif it - best_at > 4 * dist0 / step + 40:
            return count, 1
    return count, 2


def apf_among_movers(
    problem: PlanningProblem, movers: MoverPack, t0_s: float, max_steps: int
) -> MovingAPFRun:
    """Fly the velocity-aware potential from ``problem.start`` at ``t0_s`` towards its goal.

    The map, the vehicle (required clearance, cruise speed) and the gains
    (``config.apf``, ``config.time_aware``) are the problem's; ``movers`` are the tracks on the
    clock of ``t0_s``; at most ``max_steps`` steps.

    >>> from planner.problem.map_build import build_map
    >>> from planner.moving.tracks import Track
    >>> city = build_map([], bounds=(0, 0, 40, 20))
    >>> oncoming = Track.constant_velocity("o", 0.5, 0.0, (30.0, 10.0), (-3.0, 0.0))
    >>> problem = PlanningProblem(city, (5.0, 10.0), (35.0, 10.0))
    >>> run = apf_among_movers(problem, MoverPack.of([oncoming], 1.1), 0.0, max_steps=400)
    >>> run.status.value, bool(abs(run.path.points[:, 1] - 10.0).max() > 1.0)
    ('reached', True)
    """
    apf, time_aware = problem.config.apf, problem.config.time_aware
    speed_mps = problem.uav.speed_mps
    out = np.empty((max_steps + 2, 2))
    gains = np.array(
        [
            apf.attraction_gain,
            apf.repulsion_gain,
            apf.danger_distance_m,
            apf.goal_exponent,
            apf.step_m,
            apf.repulsion_gain,
            time_aware.danger_distance_m,
            time_aware.max_deceleration_mps2,
            time_aware.repulsion_floor_m,
        ]
    )
    grid = problem.city.grid
    count, status = _descend(
        problem.city.clearance_m,
        grid.frame,
        movers.arrays(),
        start=np.asarray(problem.start, dtype=float),
        t0=float(t0_s),
        target=np.asarray(problem.goal, dtype=float),
        gains=gains,
        required=problem.uav.required_clearance_m,
        speed=speed_mps,
        limit=max_steps,
        out=out,
    )
    points = out[:count].copy()
    return MovingAPFRun(TimedPath.flown(points, speed_mps, t0_s), _STATUSES[status])
