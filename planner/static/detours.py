"""APF local detours: where a path comes within the danger distance, try a potential-field detour.

Entry and exit nodes bound each run of segments closer than the danger distance; an APF descent
from entry to exit replaces the run when it is valid (keeps the required clearance), clearer
(by ``detour_min_gain_m``) and at most ``detour_max_stretch`` times as long.

A detour must keep ``needed`` (the run's clearance plus the gain) at every point, so the descent
stops as soon as a step comes closer (its own margin is half a step), and it is not tried where
the run's entry or exit is closer already: every detour starts and ends there. All runs are
judged in one kernel (:func:`_judge_runs`), a few thousand descent steps per call with a
deadline check between calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL
from planner.geometry.metrics import polyline_length
from planner.geometry.sampling import guaranteed_clearance, segment_keeps
from planner.problem.problem import PlanningProblem
from planner.static.apf import descend_whole, descent_gains
from planner.static.smoothing import segment_clearances

__all__ = ["DetourOutcome", "danger_runs", "local_detours"]

_STEPS_PER_CALL = 4_000  # descent steps between two deadline checks (a started run ends first)
# what became of a run
KEPT, CANNOT_GAIN, NOT_REACHED, TOO_LONG, NOT_CLEARER = range(5)


@dataclass(frozen=True)
class DetourOutcome:
    """The path with its kept detours, how many were tried, kept and descended.

    ``outcomes`` says, per run, what became of it: ``KEPT``, ``CANNOT_GAIN`` (its entry or
    exit is already closer than a detour must keep: not descended), ``NOT_REACHED``,
    ``TOO_LONG`` or ``NOT_CLEARER``.
    """

    points: np.ndarray
    tried: int
    kept: int
    outcomes: np.ndarray

    @property
    def descended(self) -> int:
        """Runs whose descent ran."""
        return int((self.outcomes != CANNOT_GAIN).sum())


def danger_runs(clearance: np.ndarray, danger_m: float) -> np.ndarray:
    """``(entry, exit)`` point indices (R x 2) around each run of segments closer than ``danger_m``.

    >>> danger_runs(np.array([9.0, 2.0, 3.0, 9.0, 1.0]), 6.0).tolist()
    [[1, 3], [4, 5]]
    """
    clearance = np.ascontiguousarray(clearance, dtype=float)
    runs = np.empty((clearance.size // 2 + 1, 2), dtype=np.int64)
    return runs[: _runs_below(clearance, float(danger_m), runs)]


@numba.njit(**IEEE_KERNEL)
def _runs_below(clearance, danger, runs):
    """Write the ``(entry, exit)`` of each run of values below ``danger`` to ``runs``; count."""
    count, entry = 0, -1
    for i in range(clearance.size):
        if clearance[i] < danger:
            if entry < 0:
                entry = i
        elif entry >= 0:
            runs[count, 0], runs[count, 1] = entry, i
            count, entry = count + 1, -1
    if entry >= 0:
        runs[count, 0], runs[count, 1] = entry, clearance.size
        count += 1
    return count


@numba.njit(**IEEE_KERNEL)
def _judge(field, blocks, grid, points, entry, exit_, needed, params, gains, window, scratch):
    """What becomes of one run, and the detour's point count and descent steps."""
    min_x, min_y, res = grid[0], grid[1], grid[2]
    required, stretch, step, max_iterations = params[0], params[2], params[3], params[4]
    for k in (entry, exit_):
        if guaranteed_clearance(field, min_x, min_y, res, points[k, 0], points[k, 1]) < needed:
            return CANNOT_GAIN, 0, 0
    length = polyline_length(points[entry : exit_ + 1])
    limit = min(int(stretch * length / step) + 10, int(max_iterations))
    stop_below = max(required, needed - 0.5 * step)
    status, count, steps = descend_whole(
        field, min_x, min_y, res, points[entry], points[exit_], gains, stop_below, limit,
        window, scratch,
    )  # fmt: skip
    if status != 0:
        return NOT_REACHED, count, steps
    if polyline_length(scratch[:count]) > stretch * length:
        return TOO_LONG, count, steps
    for i in range(count - 1):
        ax, ay, bx, by = scratch[i, 0], scratch[i, 1], scratch[i + 1, 0], scratch[i + 1, 1]
        if not segment_keeps(field, blocks, min_x, min_y, res, ax, ay, bx, by, needed):
            return NOT_CLEARER, count, steps
    return KEPT, count, steps


@numba.njit(**IEEE_KERNEL)
def _judge_runs(
    field,
    blocks,
    grid,
    points,
    clearance,
    runs,
    params,
    gains,
    window,
    scratch,
    out,
    outcomes,
    state,
):
    """Judge runs from ``state = (next run, rows written to out, next point to copy)`` on.

    Kept detours go to ``out`` with the path before them; returns after the run in which
    ``_STEPS_PER_CALL`` descent steps are used up, or after the last run.
    """
    required, gain = params[0], params[1]
    used = 0
    while state[0] < runs.shape[0] and used < _STEPS_PER_CALL:
        entry, exit_ = runs[state[0], 0], runs[state[0], 1]
        needed = max(required, clearance[entry:exit_].min() + gain)
        outcome, count, steps = _judge(
            field, blocks, grid, points, entry, exit_, needed, params, gains, window, scratch
        )
        outcomes[state[0]] = outcome
        used += steps
        if outcome == KEPT:
            rows, done = state[1], state[2]
            before = entry - done
            out[rows : rows + before] = points[done:entry]
            out[rows + before : rows + before + count] = scratch[:count]
            state[1], state[2] = rows + before + count, exit_ + 1
        state[0] += 1


@numba.njit(**IEEE_KERNEL)
def _capacity(points, runs, stretch, step, limit):
    """Rows enough for the path with every run replaced by its longest possible detour.

    A run's detour has at most :func:`_judge`'s step limit (from the same length) + 2 points.
    """
    rows = points.shape[0]
    for r in range(runs.shape[0]):
        length = polyline_length(points[runs[r, 0] : runs[r, 1] + 1])
        rows += min(int(stretch * length / step) + 11, limit) + 3
    return rows


def local_detours(problem: PlanningProblem, points: np.ndarray) -> DetourOutcome:
    """Replace danger-zone stretches by APF detours that are valid, clearer and not much longer."""
    config, city = problem.config, problem.city
    apf = config.apf
    points = np.ascontiguousarray(points, dtype=float)
    clearance = segment_clearances(city, points, apf.danger_distance_m)
    runs = danger_runs(clearance, apf.danger_distance_m)
    outcomes = np.full(len(runs), CANNOT_GAIN, dtype=np.int64)
    if not len(runs):
        return DetourOutcome(points, 0, 0, outcomes)
    params = np.array(
        [
            problem.required_clearance_m,
            config.detour_min_gain_m,
            config.detour_max_stretch,
            apf.step_m,
            apf.max_iterations,
        ]
    )
    grid = city.grid
    scratch = np.empty((apf.max_iterations + 2, 2))
    rows = _capacity(points, runs, config.detour_max_stretch, apf.step_m, apf.max_iterations)
    out = np.empty((rows, 2))
    state = np.zeros(3, dtype=np.int64)
    while state[0] < len(runs):
        problem.deadline.check("APF descent")
        _judge_runs(
            city.clearance_m,
            city.clearance_blocks,
            np.array(grid.frame),
            points,
            clearance,
            runs,
            params,
            gains=descent_gains(apf),
            window=apf.oscillation_window,
            scratch=scratch,
            out=out,
            outcomes=outcomes,
            state=state,
        )
    path = np.vstack([out[: state[1]], points[state[2] :]])
    return DetourOutcome(path, len(runs), int((outcomes == KEPT).sum()), outcomes)
