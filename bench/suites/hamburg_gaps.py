"""The gap: each path's length over the shortest length that keeps the same minimum clearance.

The shortest path is found by :mod:`bench.references.visibility` among the footprints near the path,
inflated by the path's own minimum clearance (in worker processes: a visibility graph per path
is the costly measure), and cross-checked against extremitypathfinder where it is installed.
The profile gap (issue 23) takes the shortest path that keeps from each piece of wall what the
path kept from it, capped at the danger distance (:mod:`bench.references.profile`): a path that
keeps 6 m where it can is not called longer than one that hugs every wall at its minimum.
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
from multiprocessing.connection import Connection

import numpy as np
import shapely

from bench.common.datasets import Footprints
from bench.common.timing import median, timed
from bench.references.profile import profile_obstacles
from bench.references.visibility import (
    ellipse_polygon,
    extremitypathfinder_length,
    inflated_obstacles,
    shortest_path,
)
from bench.scenarios.hamburg_pairs import PairOutcome
from planner import Algorithm

__all__ = ["GAP_ALGORITHMS", "CrossCheckRow", "cross_check", "measure_gaps"]

# the gap is the costly measure (a visibility graph per path): only where a target needs it
GAP_ALGORITHMS = (Algorithm.ASTAR_APF.value, Algorithm.ASTAR_SMOOTH.value)
DANGER_M = 6.0  # the profile gap's cap: the paper's danger distance


@dataclass(frozen=True)
class CrossCheckRow:
    """Our visibility-graph length against extremitypathfinder's, on the same obstacles.

    ``paths`` were tried; on ``over_budget`` of them extremitypathfinder took longer than
    ``budget_s`` and was stopped; the figures are over the others.
    """

    paths: int
    over_budget: int
    budget_s: float
    max_abs_difference_m: float
    ours_median_ms: float
    extremitypathfinder_median_ms: float


class _Footprints:
    """The building polygons with a spatial index, to inflate only those near a path."""

    def __init__(self, footprints: Footprints) -> None:
        self.geometries = np.array([o.geometry for o in footprints.obstacles], dtype=object)
        self.tree = shapely.STRtree(self.geometries)
        self.bounds = footprints.bounds

    def inflated_near(
        self, outcome: PairOutcome, tolerance_m: float, quad_segs: int
    ) -> shapely.Geometry:
        """The footprints that can matter to a path no longer than ``outcome``'s, inflated."""
        window = ellipse_polygon(outcome.start, outcome.goal, outcome.length_m)
        reach = shapely.buffer(window, outcome.min_clearance_m + 1.0)
        near = self.geometries[self.tree.query(reach)]
        return inflated_obstacles(
            near,
            outcome.min_clearance_m,
            bounds=self.bounds,
            tolerance_m=tolerance_m,
            quad_segs=quad_segs,
        )

    def profile_near(self, outcome: PairOutcome, tolerance_m: float) -> shapely.Geometry:
        """The footprints near the path, each piece of wall inflated by what the path kept."""
        window = ellipse_polygon(outcome.start, outcome.goal, outcome.length_m)
        near = self.geometries[self.tree.query(shapely.buffer(window, DANGER_M + 1.0))]
        return profile_obstacles(
            near, outcome.waypoints, DANGER_M, bounds=self.bounds, tolerance_m=tolerance_m
        )


def _shortest_lengths(
    footprints: Footprints, outcomes: Sequence[PairOutcome], tolerance_m: float, profile: bool
) -> list[tuple[float, float]]:
    """The shortest lengths at each outcome's minimum clearance and profile (one process's share).

    The second is NaN unless ``profile``.
    """
    index = _Footprints(footprints)
    lengths = []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=16)
        bound = outcome.length_m
        found = shortest_path(obstacles, outcome.start, outcome.goal, upper_bound_m=bound)
        along = math.nan
        if profile:
            walls = index.profile_near(outcome, tolerance_m)
            along = shortest_path(walls, outcome.start, outcome.goal, upper_bound_m=bound).length_m
        lengths.append((found.length_m, along))
    return lengths


def measure_gaps(
    footprints: Footprints,
    outcomes: Sequence[PairOutcome],
    *,
    tolerance_m: float = 0.02,
    algorithms: Sequence[str] = GAP_ALGORITHMS,
    pairs: int | None = None,
    workers: int = 1,
    profile: bool = False,
) -> list[PairOutcome]:
    """Fill ``shortest_m`` (the shortest length at its clearance) for reached ``algorithms``.

    With ``profile`` also ``profile_shortest_m`` (at its clearance profile). Only the first
    ``pairs`` pairs of each sampling are measured when it is given; ``workers`` processes
    share the work (the references are independent, and no timing is taken here).
    """
    wanted = [
        i
        for i, o in enumerate(outcomes)
        if o.reached
        and o.min_clearance_m > 0
        and o.algorithm in algorithms
        and (pairs is None or o.pair < pairs)
    ]
    chosen = [outcomes[i] for i in wanted]
    if workers > 1 and len(chosen) > 1:
        shares = [chosen[k::workers] for k in range(workers)]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(workers, mp_context=context) as pool:
            done = list(
                pool.map(
                    partial(
                        _shortest_lengths, footprints, tolerance_m=tolerance_m, profile=profile
                    ),
                    shares,
                )
            )
        lengths = [(0.0, 0.0)] * len(chosen)
        for k, share in enumerate(done):
            lengths[k::workers] = share
    else:
        lengths = _shortest_lengths(footprints, chosen, tolerance_m, profile)
    measured = list(outcomes)
    for i, (length, along) in zip(wanted, lengths, strict=True):
        measured[i] = replace(outcomes[i], shortest_m=length, profile_shortest_m=along)
    return measured


def _solve_in_child(sender: Connection, obstacles: shapely.Geometry, outcome: PairOutcome) -> None:
    """Send extremitypathfinder's length and time (ms) back to the parent."""
    length, ms = timed(
        extremitypathfinder_length,
        obstacles,
        outcome.start,
        outcome.goal,
        upper_bound_m=outcome.length_m,
    )
    sender.send((length, ms))


def _extremitypathfinder_within(
    budget_s: float, obstacles: shapely.Geometry, outcome: PairOutcome
) -> tuple[float, float] | None:
    """The length and time (ms) by extremitypathfinder in a child process, stopped at budget.

    ``None`` when it was stopped (its time grows fast with the corners in the ellipse).
    """
    context = multiprocessing.get_context("spawn")
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=_solve_in_child, args=(sender, obstacles, outcome))
    child.start()
    sender.close()
    answer = receiver.recv() if receiver.poll(budget_s) else None
    if answer is None:
        child.terminate()
    child.join()
    return answer


def cross_check(
    footprints: Footprints,
    outcomes: Sequence[PairOutcome],
    *,
    tolerance_m: float = 0.1,
    budget_s: float = 60.0,
) -> CrossCheckRow:
    """Solve the gap's shortest paths with both solvers on the same (coarser) obstacles.

    extremitypathfinder gets ``budget_s`` per path (a process start included).
    """
    index = _Footprints(footprints)
    differences, ours_ms, theirs_ms = [], [], []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=8)
        answer = _extremitypathfinder_within(budget_s, obstacles, outcome)
        if answer is None:
            continue
        ours, ms = timed(
            shortest_path, obstacles, outcome.start, outcome.goal, upper_bound_m=outcome.length_m
        )
        ours_ms.append(ms)
        theirs_ms.append(answer[1])
        differences.append(abs(ours.length_m - answer[0]))
    return CrossCheckRow(
        len(outcomes),
        len(outcomes) - len(differences),
        budget_s,
        max(differences, default=math.nan),
        median(ours_ms),
        median(theirs_ms),
    )
