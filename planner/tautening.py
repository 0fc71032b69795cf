"""Tautening: slide a polyline's vertices off the cell centres to shorten it, keeping each floor.

After the shortcuts every vertex still sits on a cell centre and every segment was checked
against the grid's clearance field, a lower bound that is up to about a cell too cautious. The
taut pass moves the vertices continuously: each interior vertex ``v`` between ``a`` and ``b``
tries to leave the path (the chord ``a-b``), else to slide towards the chord, towards ``a`` or
towards ``b`` (each move never lengthens ``a-v-b``), as far as a bisection finds that both its
segments keep their floors (:mod:`planner.taut_moves`). Clearance is checked exactly against the
obstacles' edges (:mod:`planner.taut_geometry` over :class:`planner.edges.EdgeIndex`), so a
segment comes to exactly its floor where it bends round a corner and never below it.
Where the shortest path would follow an arc round a corner, one vertex is a poor stand-in: so
for ``TautConfig.bend_splits`` rounds each bend gets two more vertices, one on each of its
segments at the arc's tangent points (the outer parts keep their segment's floor), the bend's
vertex moves between them, and the sweeps run again; a split that saves nothing is undone. The
parts next to a bend keep the larger of its two floors, so a low floor never spreads past it. On
the Hamburg pairs one round lowers the median gap to the shortest path at the same clearance by
0.04 to 0.16 points (Stellingen, open space: 1.26 % to 1.20 %) for 1 to 2 % more time per plan
and about a third more waypoints.

Each segment has its own floor (what the shortcut that made it had to keep: its stretch's
clearance, capped and less the slack, never less than the required clearance); a vertex that
leaves the path merges two floors into the smaller, as a shortcut over both stretches would.
The pass is deterministic, bounded by ``TautConfig.sweeps`` and the deadline, and
only ever shortens.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from planner.config import TautConfig
from planner.deadline import Deadline
from planner.edges import EdgeIndex
from planner.taut_moves import relax, split_bends

__all__ = ["TautResult", "tauten"]

_CANDIDATE_CAPACITY = 4_096  # edges near one vertex's triangle; more and the vertex stays put


@dataclass(frozen=True)
class TautResult:
    """The tautened polyline, its segments' floors, and the length it saved (m)."""

    points: np.ndarray
    floors_m: np.ndarray
    saved_m: float


@numba.njit(nogil=True, cache=True)
def _sweep(index, points, floors, prev, nxt, goal, active, steps, tolerance, stamp, mark, cands):
    """Visit every active interior vertex once, in order; returns (saved m, visits, next mark)."""
    tri = np.empty((3, 2))
    saved = 0.0
    visits = 0
    touched = np.zeros(points.shape[0], dtype=np.bool_)
    i = nxt[0]
    while i != goal:
        following = nxt[i]
        if active[i]:
            mark += 1
            visits += 1
            gain = relax(index, points, floors, prev, nxt, i, steps, stamp, mark, cands, tri)
            if gain < 0.0 or gain > tolerance:
                touched[prev[i]] = touched[following] = True
                touched[i] = gain >= 0.0
            if gain > 0.0:
                saved += gain
        i = following
    active[:] = touched
    active[0] = active[goal] = False
    return saved, visits, mark


def _alive(nxt: np.ndarray, goal: int) -> np.ndarray:
    """The indices of the vertices still on the path, in order."""
    order = [0]
    while order[-1] != goal:
        order.append(int(nxt[order[-1]]))
    return np.array(order, dtype=np.int64)


def _relax_all(
    index: EdgeIndex,
    points: np.ndarray,
    floors: np.ndarray,
    config: TautConfig,
    deadline: Deadline,
) -> tuple[np.ndarray, np.ndarray]:
    """Relax until nothing moves by ``tolerance_m`` or ``sweeps`` are done; split bends, again.

    New vertices go after the input's (``capacity`` holds each round's two per vertex).
    """
    n = len(points)
    goal = n - 1
    capacity = n * 3**config.bend_splits
    points = np.concatenate([points, np.zeros((capacity - n, 2))])
    floors = np.concatenate([floors, np.zeros(capacity - n + 1)])  # floors[i]: from i onwards
    prev = np.concatenate([np.arange(-1, n - 1), np.full(capacity - n, -1)]).astype(np.int64)
    nxt = np.concatenate([np.arange(1, n + 1), np.full(capacity - n, -1)]).astype(np.int64)
    active = np.zeros(capacity, dtype=np.bool_)
    active[1:goal] = True
    cands = np.empty(_CANDIDATE_CAPACITY, dtype=np.int64)
    stamp = np.zeros(len(index.edges), dtype=np.int64)  # the last visit that saw each edge
    kernel = (index.edges, index.starts, index.members, index.origin, index.bucket_m,
              index.rows, index.cols)  # fmt: skip
    mark, size = 0, n
    for split in range(config.bend_splits + 1):
        if split:
            deadline.check("tautening")
            _, size, mark = split_bends(
                kernel, points, floors, prev, nxt, goal, size, config.bisection_steps,
                config.tolerance_m, stamp, mark, cands, active,
            )  # fmt: skip
        for _ in range(config.sweeps):
            deadline.check("tautening")
            _, visits, mark = _sweep(
                kernel, points, floors, prev, nxt, goal, active, config.bisection_steps,
                config.tolerance_m, stamp, mark, cands,
            )  # fmt: skip
            if not active.any() or visits == 0:
                break
    kept = _alive(nxt, goal)
    return points[kept], floors[kept[:-1]]


def tauten(
    index: EdgeIndex,
    points: np.ndarray,
    floors_m: np.ndarray,
    config: TautConfig | None = None,
    *,
    deadline: Deadline | None = None,
) -> TautResult:
    """Shorten ``points`` by moving its interior vertices; segment ``i`` keeps ``floors_m[i]``.

    Every segment of the input must keep its floor (the shortcuts' output does, checked more
    cautiously); so does every segment of the output, checked exactly against ``index``.

    >>> import shapely
    >>> from planner.types import Bounds
    >>> index = EdgeIndex.over([shapely.box(4, 0, 6, 4)], Bounds(0, 0, 10, 10))
    >>> bent = np.array([[0.5, 2.0], [5.0, 6.5], [9.5, 2.0]])
    >>> result = tauten(index, bent, np.array([1.0, 1.0]))
    >>> result.points.round(2).tolist(), round(result.saved_m, 2)
    ([[0.5, 2.0], [3.45, 4.86], [5.69, 5.69], [9.5, 2.0]], 0.92)
    >>> bool(index.polyline_distance(result.points) >= 1.0)
    True

    Without the bend splits the bend stays one vertex, higher above the box:

    >>> one = tauten(index, bent, np.array([1.0, 1.0]), TautConfig(bend_splits=0))
    >>> one.points.round(2).tolist(), round(one.saved_m, 2)
    ([[0.5, 2.0], [5.0, 6.38], [9.5, 2.0]], 0.17)
    """
    config = config or TautConfig()
    deadline = deadline or Deadline.never()
    points = np.ascontiguousarray(points, dtype=float)
    floors = np.ascontiguousarray(floors_m, dtype=float)
    if len(points) < 3:
        return TautResult(points, floors, 0.0)
    if not len(index.edges):  # nothing to keep clear of: the chord
        chord = points[[0, -1]]
        return TautResult(chord, floors.min(keepdims=True), _saved(points, chord))
    taut, taut_floors = _relax_all(index, points, floors, config, deadline)
    return TautResult(taut, taut_floors, _saved(points, taut))


def _saved(before: np.ndarray, after: np.ndarray) -> float:
    """Length of ``before`` less that of ``after`` (m)."""
    return float(
        np.hypot(*np.diff(before, axis=0).T).sum() - np.hypot(*np.diff(after, axis=0).T).sum()
    )
