"""Moving obstacles packed for numba kernels: exact separation margins of timed segments.

:class:`MoverPack` lays tracks out as flat arrays (samples of track ``k`` are
``offsets[k]:offsets[k + 1]``), with the separation each one requires of the UAV's centre.
The kernels compute, in closed form, the smallest ``distance - required`` over a timed segment
(the UAV moving linearly from ``a`` at ``ta`` to ``b`` at ``tb``, or holding if ``a == b``):
the time span is cut at the track's sample times and on each piece the relative motion is
linear, so its closest approach is ``s* = clamp(-r0.v / v.v, 0, 1)``
(:func:`planner.geometry.primitives.closest_approach`). These are the same formulas as
:mod:`planner.moving.separation` (which serves Python callers); tests cross-check them.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numba
import numpy as np

from planner.core.jit import HOT_KERNEL
from planner.core.timed_path import TimedPath
from planner.core.types import Separation
from planner.geometry.primitives import box_gap, closest_approach
from planner.moving.tracks import Track

__all__ = [
    "MoverPack",
    "mover_at",
    "path_margin",
    "segment_margin",
    "track_margins",
]


@dataclass(frozen=True, eq=False)
class MoverPack:
    """Tracks as flat arrays, with ``required_m`` = UAV clearance + each obstacle's radius.

    ``tracks`` are the tracks packed (kernel index ``k`` is ``tracks[k]``). Packing copies every
    sample: a plan or a replanning decision packs its tracks once and passes the pack down.

    >>> pack = MoverPack.of([Track.constant_velocity("a", 1.0, 0.0, (0, 0), (1, 0))], 1.1)
    >>> pack.count, pack.required_m.tolist(), pack.offsets.tolist()
    (1, [2.1], [0, 1])
    >>> pack.shifted(-2.0).times_s.tolist(), pack.shifted(-2.0).tracks[0].times_s.tolist()
    ([-2.0], [-2.0])
    """

    tracks: tuple[Track, ...]
    times_s: np.ndarray
    positions_m: np.ndarray
    offsets: np.ndarray
    velocities_mps: np.ndarray
    required_m: np.ndarray

    @classmethod
    def of(cls, tracks: Sequence[Track], clearance_m: float) -> MoverPack:
        """Pack ``tracks`` for a UAV that keeps ``clearance_m`` (radius + safety distance)."""
        counts = [len(t.times_s) for t in tracks]
        return cls(
            tracks=tuple(tracks),
            times_s=np.concatenate([t.times_s for t in tracks]) if tracks else np.zeros(0),
            positions_m=(
                np.vstack([t.positions_m for t in tracks]) if tracks else np.zeros((0, 2))
            ),
            offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
            velocities_mps=(
                np.vstack([t.velocity_after_mps for t in tracks]) if tracks else np.zeros((0, 2))
            ),
            required_m=np.array([clearance_m + t.radius_m for t in tracks], dtype=float),
        )

    @property
    def count(self) -> int:
        """Number of tracks."""
        return len(self.tracks)

    def shifted(self, dt_s: float) -> MoverPack:
        """The same pack on a clock ``dt_s`` later: each track's :meth:`Track.shifted`."""
        shifted = tuple(track.shifted(dt_s) for track in self.tracks)
        return replace(self, tracks=shifted, times_s=self.times_s + dt_s)

    def separations(self, path: TimedPath) -> tuple[Separation, ...]:
        """The closest approach of a timed path to each track, exact, in a kernel.

        The same figures as :func:`planner.moving.separation.separations` (tests cross-check them).

        >>> pack = MoverPack.of([Track.from_samples("pole", 1.0, [(0.0, (5.0, 3.0))])], 1.1)
        >>> pack.separations(TimedPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 5.0]))
        (Separation(obstacle_id='pole', distance_m=3.0, time_s=2.5),)
        """
        out = np.empty((self.count, 2))
        times = np.ascontiguousarray(path.times_s)
        points = np.ascontiguousarray(path.points)
        track_margins(*self.arrays(), times, points, out)
        return tuple(
            Separation(track.id, float(margin + required), float(when))
            for track, (margin, when), required in zip(
                self.tracks, out, self.required_m, strict=True
            )
        )

    @functools.cached_property
    def boxes(self) -> np.ndarray:
        """Each track's box over all time: ``(min x, min y, max x, max y)`` per row.

        A track that goes on moving after its last sample has no bound (infinite sides).
        """
        if self.count == 0:
            return np.zeros((0, 4))
        starts = self.offsets[:-1]
        low = np.minimum.reduceat(self.positions_m, starts, axis=0)
        high = np.maximum.reduceat(self.positions_m, starts, axis=0)
        moving = (self.velocities_mps != 0.0).any(axis=1)
        low[moving], high[moving] = -np.inf, np.inf
        return np.ascontiguousarray(np.hstack([low, high]))

    def keeps(self, path: TimedPath) -> bool:
        """Whether the path keeps every track's separation: ``margin(path)[0] >= 0``, sooner.

        A track, or a segment of the path, whose box is farther than the separation (and a
        micrometre) from the other's is not looked at closer: its margin cannot be negative.

        >>> pack = MoverPack.of([Track.from_samples("pole", 1.0, [(0.0, (5.0, 3.0))])], 1.1)
        >>> pack.keeps(TimedPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 5.0]))
        True
        >>> pack.keeps(TimedPath([[0.0, 2.0], [10.0, 2.0]], [0.0, 5.0]))
        False
        """
        times = np.ascontiguousarray(path.times_s, dtype=float)
        points = np.ascontiguousarray(path.points, dtype=float)
        return bool(_keeps(*self.arrays(), self.boxes, times, points))

    def margin(self, path: TimedPath) -> tuple[float, int, float]:
        """The smallest ``distance - required`` over the path and every track: (margin, k, t).

        ``k`` is the track's index (-1 and ``inf`` without tracks), ``t`` when it happens.

        >>> pack = MoverPack.of([Track.from_samples("pole", 1.0, [(0.0, (5.0, 3.0))])], 1.1)
        >>> margin, k, t = pack.margin(TimedPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 5.0]))
        >>> round(margin, 6), k, t
        (0.9, 0, 2.5)
        """
        last = len(path.times_s) - 1
        margin, k, when = path_margin(*self.arrays(), path.times_s, path.points, 0, last)
        return float(margin), int(k), float(when)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The arrays in the order the kernels take them."""
        return (
            self.times_s,
            self.positions_m,
            self.offsets,
            self.velocities_mps,
            self.required_m,
        )


@numba.njit(**HOT_KERNEL)
def mover_at(times, positions, offsets, velocities, k, t):
    """Position and velocity ``(x, y, vx, vy)`` of track ``k`` at time ``t``."""
    lo, hi = offsets[k], offsets[k + 1]
    if t <= times[lo]:
        return positions[lo, 0], positions[lo, 1], 0.0, 0.0
    if t >= times[hi - 1]:
        vx, vy = velocities[k, 0], velocities[k, 1]
        dt = t - times[hi - 1]
        return positions[hi - 1, 0] + vx * dt, positions[hi - 1, 1] + vy * dt, vx, vy
    i = lo + np.searchsorted(times[lo:hi], t, side="right") - 1
    span = times[i + 1] - times[i]
    vx = (positions[i + 1, 0] - positions[i, 0]) / span
    vy = (positions[i + 1, 1] - positions[i, 1]) / span
    dt = t - times[i]
    return positions[i, 0] + vx * dt, positions[i, 1] + vy * dt, vx, vy


@numba.njit(**HOT_KERNEL)
def _next_break(times, offsets, k, t):
    """The first sample time of track ``k`` strictly after ``t`` (``inf`` if none)."""
    lo, hi = offsets[k], offsets[k + 1]
    i = lo + np.searchsorted(times[lo:hi], t, side="right")
    return times[i] if i < hi else np.inf


@numba.njit(**HOT_KERNEL)
def segment_margin(times, positions, offsets, velocities, required, k, ax, ay, ta, bx, by, tb):
    """Smallest ``distance - required[k]`` over the timed segment, and the time it happens."""
    span = tb - ta
    ux = (bx - ax) / span if span > 0 else 0.0
    uy = (by - ay) / span if span > 0 else 0.0
    best, best_t = np.inf, ta
    cur = ta
    mx, my, _, _ = mover_at(times, positions, offsets, velocities, k, cur)
    rx0, ry0 = ax - mx, ay - my
    while True:
        nxt = min(tb, _next_break(times, offsets, k, cur))
        mx, my, _, _ = mover_at(times, positions, offsets, velocities, k, nxt)
        px, py = ax + ux * (nxt - ta), ay + uy * (nxt - ta)
        rx1, ry1 = px - mx, py - my
        gap, s = closest_approach(rx0, ry0, rx1 - rx0, ry1 - ry0, 1.0)
        d = gap - required[k]
        if d < best:
            best, best_t = d, cur + s * (nxt - cur)
        if nxt >= tb:
            return best, best_t
        cur, rx0, ry0 = nxt, rx1, ry1


@numba.njit(**HOT_KERNEL)
def _track_margin(times, positions, offsets, velocities, required, k, path_t, path_xy, first,
                  last):  # fmt: skip
    """Smallest margin of track ``k`` over path segments ``first..last-1``, and its time.

    A path of one point (``first == last``) is checked at that point and instant.
    """
    best, best_t = np.inf, np.nan
    for i in range(first, max(last, first + 1)):
        j = min(i + 1, last)
        margin, when = segment_margin(
            times, positions, offsets, velocities, required, k,
            path_xy[i, 0], path_xy[i, 1], path_t[i],
            path_xy[j, 0], path_xy[j, 1], path_t[j],
        )  # fmt: skip
        if margin < best:
            best, best_t = margin, when
    return best, best_t


@numba.njit(**HOT_KERNEL)
def track_margins(times, positions, offsets, velocities, required, path_t, path_xy, out):
    """Fill ``out`` (K x 2) with each track's smallest margin over the path and its time."""
    last = path_t.shape[0] - 1
    for k in range(offsets.shape[0] - 1):
        out[k, 0], out[k, 1] = _track_margin(
            times, positions, offsets, velocities, required, k, path_t, path_xy, 0, last
        )


_BOX_SLACK_M = 1e-6  # a box this much farther than the separation cannot round to a conflict


@numba.njit(**HOT_KERNEL)
def _keeps(times, positions, offsets, velocities, required, boxes, path_t, path_xy):
    """Whether no segment of the path comes within any track's separation (see keeps)."""
    last = path_t.shape[0] - 1
    px0, py0, px1, py1 = path_xy[0, 0], path_xy[0, 1], path_xy[0, 0], path_xy[0, 1]
    for i in range(1, last + 1):
        px0, px1 = min(px0, path_xy[i, 0]), max(px1, path_xy[i, 0])
        py0, py1 = min(py0, path_xy[i, 1]), max(py1, path_xy[i, 1])
    for k in range(offsets.shape[0] - 1):
        enough = required[k] + _BOX_SLACK_M
        x0, y0, x1, y1 = boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]
        if box_gap(px0, py0, px1, py1, x0, y0, x1, y1) > enough:
            continue
        for i in range(max(last, 1)):
            j = min(i + 1, last)
            ax, ay, bx, by = path_xy[i, 0], path_xy[i, 1], path_xy[j, 0], path_xy[j, 1]
            if box_gap(ax, ay, bx, by, x0, y0, x1, y1) > enough:
                continue
            margin, _ = segment_margin(
                times, positions, offsets, velocities, required, k, ax, ay, path_t[i], bx, by,
                path_t[j],
            )  # fmt: skip
            if margin < 0:
                return False
    return True


@numba.njit(**HOT_KERNEL)
def path_margin(times, positions, offsets, velocities, required, path_t, path_xy, first, last):
    """Smallest margin over path segments ``first..last-1`` and all tracks: (margin, k, t).

    A path of one point (``first == last``) is checked at that point and instant.
    """
    best, best_k, best_t = np.inf, -1, np.nan
    for k in range(offsets.shape[0] - 1):
        margin, when = _track_margin(
            times, positions, offsets, velocities, required, k, path_t, path_xy, first, last
        )
        if margin < best:
            best, best_k, best_t = margin, k, when
    return best, best_k, best_t
