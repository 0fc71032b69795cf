"""The gap: each path's length over the shortest length that keeps the same minimum clearance.

The shortest path is found by :mod:`bench.visibility` among the footprints near the path,
inflated by the path's own minimum clearance (in worker processes: a visibility graph per path
is the costly measure), and cross-checked against extremitypathfinder where it is installed.
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import partial

import numpy as np
import shapely

from bench.datasets import Footprints
from bench.hamburg_pairs import PairOutcome
from bench.timing import median, timed
from bench.visibility import (
    ellipse_polygon,
    extremitypathfinder_length,
    inflated_obstacles,
    shortest_path,
)
from planner import Algorithm

__all__ = ["GAP_ALGORITHMS", "CrossCheckRow", "cross_check", "measure_gaps"]

# the gap is the costly measure (a visibility graph per path): only where a target needs it
GAP_ALGORITHMS = (Algorithm.ASTAR_APF.value, Algorithm.ASTAR_SMOOTH.value)


@dataclass(frozen=True)
class CrossCheckRow:
    """Our visibility-graph length against extremitypathfinder's, on the same obstacles."""

    paths: int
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
            near, outcome.min_clearance_m, bounds=self.bounds, tolerance_m=tolerance_m,
            quad_segs=quad_segs,
        )  # fmt: skip


def _shortest_lengths(
    footprints: Footprints, outcomes: Sequence[PairOutcome], tolerance_m: float
) -> list[float]:
    """The shortest length at each outcome's own minimum clearance (one process's share)."""
    index = _Footprints(footprints)
    lengths = []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=16)
        found = shortest_path(
            obstacles, outcome.start, outcome.goal, upper_bound_m=outcome.length_m
        )
        lengths.append(found.length_m)
    return lengths


def measure_gaps(
    footprints: Footprints,
    outcomes: Sequence[PairOutcome],
    *,
    tolerance_m: float = 0.02,
    algorithms: Sequence[str] = GAP_ALGORITHMS,
    pairs: int | None = None,
    workers: int = 1,
) -> list[PairOutcome]:
    """Fill ``shortest_m`` (the shortest length at its clearance) for reached ``algorithms``.

    Only the first ``pairs`` pairs of each sampling are measured when it is given; ``workers``
    processes share the work (the references are independent, and no timing is taken here).
    """
    wanted = [
        i
        for i, o in enumerate(outcomes)
        if o.reached and o.min_clearance_m > 0 and o.algorithm in algorithms
        and (pairs is None or o.pair < pairs)
    ]  # fmt: skip
    chosen = [outcomes[i] for i in wanted]
    if workers > 1 and len(chosen) > 1:
        shares = [chosen[k::workers] for k in range(workers)]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(workers, mp_context=context) as pool:
            done = list(
                pool.map(partial(_shortest_lengths, footprints, tolerance_m=tolerance_m), shares)
            )
        lengths = [0.0] * len(chosen)
        for k, share in enumerate(done):
            lengths[k::workers] = share
    else:
        lengths = _shortest_lengths(footprints, chosen, tolerance_m)
    measured = list(outcomes)
    for i, length in zip(wanted, lengths, strict=True):
        measured[i] = replace(outcomes[i], shortest_m=length)
    return measured


def cross_check(
    footprints: Footprints, outcomes: Sequence[PairOutcome], *, tolerance_m: float = 0.1
) -> CrossCheckRow:
    """Solve the gap's shortest paths with both solvers on the same (coarser) obstacles."""
    index = _Footprints(footprints)
    differences, ours_ms, theirs_ms = [], [], []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=8)
        ours, ms = timed(
            shortest_path, obstacles, outcome.start, outcome.goal, upper_bound_m=outcome.length_m
        )
        ours_ms.append(ms)
        theirs, ms = timed(
            extremitypathfinder_length, obstacles, outcome.start, outcome.goal,
            upper_bound_m=outcome.length_m,
        )  # fmt: skip
        theirs_ms.append(ms)
        differences.append(abs(ours.length_m - theirs))
    return CrossCheckRow(
        len(outcomes), max(differences, default=math.nan), median(ours_ms), median(theirs_ms)
    )
