"""Artificial potential field descent with goal-aware repulsion (Ge and Cui), bounded.

Forces on the UAV at ``p``, with target ``T``, clearance ``d`` and danger distance ``rho``:

* attraction ``k_att * (T - p)``;
* for ``d < rho``, obstacle-to-UAV repulsion ``k_rep (1/d - 1/rho) / d**2 * |T - p|**n``
  along the clearance gradient, and UAV-to-target ``n/2 k_rep (1/d - 1/rho)**2 |T - p|**(n-1)``
  towards the target, so that the repulsion fades near the target.

The UAV moves a fixed step along the resultant. The run stops when it reaches the target,
when the force vanishes (local minimum), when it stops getting closer for a window of steps
(oscillation, or a local minimum if it also stays in place), at the iteration bound, or before
a step would break the required clearance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.config import APFConfig
from planner.core.deadline import Deadline
from planner.core.jit import IEEE_KERNEL, INLINE
from planner.core.types import PlanStatus
from planner.geometry.sampling import gradient, guaranteed_clearance
from planner.problem.maps import PlanningMap

__all__ = ["APFRun", "Descent", "apf_descend", "descend_whole", "descent_gains", "static_force"]

_STATUSES = (
    PlanStatus.REACHED,
    PlanStatus.LOCAL_MINIMUM,
    PlanStatus.OSCILLATION,
    PlanStatus.ITERATION_LIMIT,
    PlanStatus.COLLISION,
)


@dataclass(frozen=True)
class APFRun:
    """The points visited (N x 2, from the start), how the run ended and its iterations."""

    points: np.ndarray
    status: PlanStatus
    iterations: int


@dataclass(frozen=True)
class Descent:
    """How one descent runs: its gains and bounds, the clearance it keeps, its deadline.

    The iteration bound is ``config.max_iterations`` unless ``max_iterations`` is smaller.
    """

    config: APFConfig
    required_m: float
    max_iterations: int | None = None
    deadline: Deadline | None = None

    @property
    def iteration_limit(self) -> int:
        """The bound on the descent's steps."""
        if self.max_iterations is None:
            return self.config.max_iterations
        return min(self.max_iterations, self.config.max_iterations)


@numba.njit(**INLINE)
def static_force(field, min_x, min_y, res, px, py, tx, ty, gains):
    """The attraction and the goal-aware static repulsion at ``p`` towards target ``T``."""
    k_att, k_rep, rho, n = gains[0], gains[1], gains[2], gains[3]
    dx, dy = tx - px, ty - py
    dist = math.hypot(dx, dy)
    fx, fy = k_att * dx, k_att * dy
    d = max(guaranteed_clearance(field, min_x, min_y, res, px, py), 1e-6)
    if d < rho and dist > 0:
        gx, gy = gradient(field, min_x, min_y, res, px, py)
        a = 1.0 / d - 1.0 / rho
        push = k_rep * a / (d * d) * dist**n
        pull = 0.5 * n * k_rep * a * a * dist ** (n - 1) / dist
        fx += push * gx + pull * dx
        fy += push * gy + pull * dy
    return fx, fy


_RUNNING = -1
_CHUNK = 4_000  # descent steps between two deadline checks


@numba.njit(**IEEE_KERNEL)
def _descend(field, min_x, min_y, res, target, gains, required, max_iter, window, out, state, best):  # noqa: E501
    """Run up to ``_CHUNK`` steps from ``state = (points so far, best step, step)``.

    ``best[0]`` is the smallest distance to the target so far. Returns the status code, or
    ``_RUNNING`` when the chunk ended first.
    """
    step = gains[4]
    count, best_at, first = state[0], state[1], state[2]
    px, py = out[count - 1, 0], out[count - 1, 1]
    tx, ty = target[0], target[1]
    for it in range(first, min(max_iter, first + _CHUNK)):
        state[0], state[1], state[2] = count, best_at, it
        dx, dy = tx - px, ty - py
        dist = math.hypot(dx, dy)
        if dist <= step:
            out[count, 0], out[count, 1] = tx, ty
            state[0] = count + 1
            return 0
        fx, fy = static_force(field, min_x, min_y, res, px, py, tx, ty, gains)
        norm = math.hypot(fx, fy)
        if norm < 1e-12:
            return 1
        nx, ny = px + step * fx / norm, py + step * fy / norm
        if guaranteed_clearance(field, min_x, min_y, res, nx, ny) - 0.5 * step < required:
            return 4
        px, py = nx, ny
        out[count, 0], out[count, 1] = px, py
        count += 1
        state[0] = count
        dist = math.hypot(tx - px, ty - py)
        if dist < best[0] - 0.5 * step:
            best[0], best_at = dist, it
            state[1] = it
        elif it - best_at > window:
            span = math.hypot(px - out[count - window, 0], py - out[count - window, 1])
            return 1 if span < 2 * step else 2
    state[2] = min(max_iter, first + _CHUNK)
    return 3 if state[2] >= max_iter else _RUNNING


@numba.njit(**IEEE_KERNEL)
def descend_whole(field, min_x, min_y, res, start, target, gains, required, limit, window, out):
    """The whole descent of :func:`apf_descend` in one kernel call: (status code, points, steps).

    For kernels that bound their own work: ``limit`` bounds the steps, ``out`` (at least
    ``limit + 2`` rows) receives the points. The chunks are those of :func:`apf_descend`,
    so the points are the same.
    """
    out[0, 0], out[0, 1] = start[0], start[1]
    state = np.array([1, 0, 0], dtype=np.int64)
    best = np.array([math.hypot(target[0] - start[0], target[1] - start[1])])
    status = _RUNNING
    while status == _RUNNING:
        status = _descend(
            field, min_x, min_y, res, target, gains, required, limit, window, out, state, best
        )
    return status, state[0], state[2]


def apf_descend(
    city: PlanningMap, start: tuple[float, float], target: tuple[float, float], descent: Descent
) -> APFRun:
    """Descend the potential from ``start`` to ``target`` on the map's clearance field.

    The descent runs in chunks of ``_CHUNK`` steps, with a check of ``descent.deadline``
    between them, for at most ``descent.iteration_limit`` steps.

    >>> from planner.problem.map_build import build_map
    >>> wall = [(9, 2), (11, 2), (11, 18), (9, 18)]
    >>> city = build_map([wall], bounds=(0, 0, 20, 20), resolution=0.5)
    >>> apf_descend(city, (5.0, 10.0), (15.0, 10.0), Descent(APFConfig(), 1.1)).status.value
    'local_minimum'
    >>> apf_descend(city, (5.0, 1.0), (5.0, 19.0), Descent(APFConfig(), 1.1)).status.value
    'reached'
    """
    config, limit = descent.config, descent.iteration_limit
    out = np.empty((limit + 2, 2))
    gains = descent_gains(config)
    grid = city.grid
    deadline = descent.deadline or Deadline.never()
    out[0] = start
    state = np.array([1, 0, 0], dtype=np.int64)
    best = np.array([math.hypot(target[0] - start[0], target[1] - start[1])])
    status = _RUNNING
    while status == _RUNNING:
        deadline.check("APF descent")
        status = _descend(
            city.clearance_m,
            *grid.frame,
            target=np.asarray(target, dtype=float),
            gains=gains,
            required=descent.required_m,
            max_iter=limit,
            window=config.oscillation_window,
            out=out,
            state=state,
            best=best,
        )
    return APFRun(out[: state[0]].copy(), _STATUSES[status], int(state[2]))


def descent_gains(config: APFConfig) -> np.ndarray:
    """The gains the kernels read: attraction, repulsion, danger distance, exponent, step."""
    return np.array(
        [
            config.attraction_gain,
            config.repulsion_gain,
            config.danger_distance_m,
            config.goal_exponent,
            config.step_m,
        ]
    )
