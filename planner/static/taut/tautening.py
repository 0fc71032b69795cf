"""Tautening: slide a polyline's vertices off the cell centres to shorten it, keeping each floor.

After the shortcuts every vertex still sits on a cell centre and every segment was checked
against the grid's clearance field, a lower bound that is up to about a cell too cautious. The
taut pass moves the vertices continuously: each interior vertex ``v`` between ``a`` and ``b``
tries to leave the path (the chord ``a-b``), else to slide towards the chord, towards ``a`` or
towards ``b`` (each move never lengthens ``a-v-b``), as far as a bisection finds that both its
segments keep the floors (:mod:`planner.static.taut.moves`). Clearance is checked exactly against
the obstacles' edges (:mod:`planner.static.taut.geometry` over
:class:`planner.geometry.edges.EdgeIndex`), so a
segment comes to exactly its floor where it bends round a corner and never below it.
Where the shortest path would follow an arc round a corner, one vertex is a poor stand-in: so
for ``TautConfig.bend_splits`` rounds each bend gets two more vertices, one on each of its
segments at the arc's tangent points, the bend's vertex moves between them, and the sweeps run
again; a split that saves nothing is undone.

The floors belong to the walls, not to the moving segments (:mod:`planner.static.taut.walls`, the
issue's item 2): each 1 m piece of wall keeps the floor of the input's segment nearest to it
(what the shortcut that made it had to keep: its stretch's clearance, capped and less the
slack, never less than the required clearance). So a narrow passage's low floor stays with the
passage's walls: no vertex that leaves or slides lets it reach a wall the path passed higher.
(Per-segment floors, merged into the smaller when a vertex left, let it: on the Hamburg pairs
most paths came closer to some wall than the stretch that passed it had to keep, by up to
3.7 m; see :mod:`bench.ab.floor_keeping`.) The output's ``floors_m`` are still the stretches'
floors (the smaller of two that merge), for the record: a segment may pass another stretch's
wall closer than its own, down to that wall's floor.

The pass is deterministic and only ever shortens. It is bounded by ``TautConfig.sweeps``, and
by the deadline, checked every :data:`_VISITS` vertex visits (a kernel call does no more).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from planner.core.config import TautConfig
from planner.core.deadline import Deadline
from planner.core.jit import KERNEL
from planner.geometry.edges import EdgeIndex
from planner.static.taut.moves import relax, split_bends
from planner.static.taut.walls import Walls, walls_of

__all__ = ["TautResult", "tauten"]

_CANDIDATE_CAPACITY = 4_096  # edges near one vertex's triangle; more and the vertex stays put
_VISITS = 256  # vertex visits per kernel call: the deadline is checked between them


@dataclass(frozen=True)
class TautResult:
    """The tautened polyline, its segments' floors, and the length it saved (m)."""

    points: np.ndarray
    floors_m: np.ndarray
    saved_m: float


@numba.njit(**KERNEL)
def _sweep(index, walls, points, floors, prev, nxt, goal, active, touched, i, budget, steps,
           tolerance, stamp, mark, cands):  # fmt: skip
    """Visit the active interior vertices from ``i`` on, in order, at most ``budget`` of them.

    Marks in ``touched`` the vertices to visit next sweep. Returns (visits, next mark, the
    vertex to go on from: ``goal`` when the sweep is done).
    """
    tri = np.empty((3, 2))
    visits = 0
    while i != goal and visits < budget:
        following = nxt[i]
        if active[i]:
            mark += 1
            visits += 1
            gain = relax(index, walls, points, floors, prev, nxt, i, steps, stamp, mark, cands,
                         tri)  # fmt: skip
            if gain < 0.0 or gain > tolerance:
                touched[prev[i]] = touched[following] = True
                touched[i] = gain >= 0.0
        i = following
    return visits, mark, i


def _alive(nxt: np.ndarray, goal: int) -> np.ndarray:
    """The indices of the vertices still on the path, in order."""
    order = [0]
    while order[-1] != goal:
        order.append(int(nxt[order[-1]]))
    return np.array(order, dtype=np.int64)


@dataclass
class _Pass:
    """The state of one taut pass over a path: a linked list of vertices, and the kernels' room.

    ``floors[i]`` is the floor of the stretch from vertex ``i`` to ``nxt[i]``; new vertices go
    after the input's (``capacity`` holds each round's two per vertex).
    """

    index: tuple
    walls: Walls
    points: np.ndarray
    floors: np.ndarray
    prev: np.ndarray
    nxt: np.ndarray
    active: np.ndarray
    config: TautConfig
    size: int
    stamp: np.ndarray  # the last visit (``mark``) that saw each edge
    mark: int = 0
    cands: np.ndarray = field(default_factory=lambda: np.empty(_CANDIDATE_CAPACITY, np.int64))

    @classmethod
    def over(cls, index: EdgeIndex, points: np.ndarray, floors: np.ndarray, config: TautConfig):
        """The pass over ``points`` (segment ``i`` keeping ``floors[i]``), every vertex active."""
        n = len(points)
        capacity = n * 3**config.bend_splits
        active = np.zeros(capacity, dtype=np.bool_)
        active[1 : n - 1] = True
        kernel = index.kernel_arrays
        return cls(
            index=kernel,
            walls=walls_of(points, floors, len(index.edges)),
            points=np.concatenate([points, np.zeros((capacity - n, 2))]),
            floors=np.concatenate([floors, np.zeros(capacity - n + 1)]),
            prev=np.concatenate([np.arange(-1, n - 1), np.full(capacity - n, -1)]).astype(np.int64),
            nxt=np.concatenate([np.arange(1, n + 1), np.full(capacity - n, -1)]).astype(np.int64),
            active=active,
            config=config,
            size=n,
            stamp=np.zeros(len(index.edges), dtype=np.int64),
        )

    @property
    def goal(self) -> int:
        """The goal's vertex (the input's last)."""
        return len(self.walls.path) - 1

    @property
    def path_arrays(self) -> tuple:
        """The edges, the walls and the linked path (points, floors, links, goal) for a kernel."""
        return (self.index, self.walls, self.points, self.floors, self.prev, self.nxt, self.goal)

    @property
    def visit_arrays(self) -> tuple:
        """What a kernel's visits write: the edges' stamps, the latest mark, the candidates."""
        return (self.stamp, self.mark, self.cands)

    def sweep(self, deadline: Deadline) -> int:
        """Visit every active vertex once, ``_VISITS`` per kernel call; returns the visits."""
        touched = np.zeros_like(self.active)
        steps, tolerance = self.config.bisection_steps, self.config.tolerance_m
        i, visits = int(self.nxt[0]), 0
        while i != self.goal:
            deadline.check("tautening")
            done, self.mark, i = _sweep(
                *self.path_arrays,
                self.active,
                touched,
                i,
                _VISITS,
                steps,
                tolerance,
                *self.visit_arrays,
            )
            visits += done
        self.active[:] = touched
        self.active[0] = self.active[self.goal] = False
        return visits

    def split(self, deadline: Deadline) -> None:
        """Split the bends, ``_VISITS`` per kernel call."""
        steps, tolerance = self.config.bisection_steps, self.config.tolerance_m
        i = int(self.nxt[0])
        while i != self.goal:
            deadline.check("tautening")
            self.size, self.mark, i = split_bends(
                *self.path_arrays,
                self.size,
                i,
                _VISITS,
                steps,
                tolerance,
                *self.visit_arrays,
                self.active,
            )
        self.active[0] = self.active[self.goal] = False

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The vertices still on the path, in order, and their stretches' floors."""
        kept = _alive(self.nxt, self.goal)
        return self.points[kept], self.floors[kept[:-1]]


def _relax_all(
    index: EdgeIndex,
    points: np.ndarray,
    floors: np.ndarray,
    config: TautConfig,
    deadline: Deadline,
) -> tuple[np.ndarray, np.ndarray]:
    """Relax until nothing moves by ``tolerance_m`` or ``sweeps`` are done; split bends, again."""
    taut = _Pass.over(index, points, floors, config)
    for split in range(config.bend_splits + 1):
        if split:
            taut.split(deadline)
        for _ in range(config.sweeps):
            if taut.sweep(deadline) == 0 or not taut.active.any():
                break
    return taut.result()


def tauten(
    index: EdgeIndex,
    points: np.ndarray,
    floors_m: np.ndarray,
    config: TautConfig | None = None,
    *,
    deadline: Deadline | None = None,
) -> TautResult:
    """Shorten ``points`` by moving its interior vertices; the walls keep the input's floors.

    Every segment ``i`` of the input must keep ``floors_m[i]`` (the shortcuts' output does,
    checked more cautiously); the output keeps from each piece of wall the floor of the input's
    segment nearest to it, checked exactly against ``index``.

    >>> import shapely
    >>> from planner.core.types import Bounds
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
