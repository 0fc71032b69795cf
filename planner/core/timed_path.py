"""A path with its times: one shape wherever a timed path travels (m, s)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TimedPath"]


@dataclass(frozen=True, eq=False)
class TimedPath:
    """A path in time: ``points`` (N x 2, metres) reached at ``times_s`` (N seconds), N >= 1.

    It moves linearly between its points (a wait is two points at one position) and holds its
    first and last points outside its time span. Times never decrease (the exact separation
    checks of :mod:`planner.moving.separation` refuse a path whose times go back).

    >>> path = TimedPath([[0.0, 0.0], [10.0, 0.0], [10.0, 0.0]], [0.0, 5.0, 7.0])
    >>> path.position_at(2.0).tolist(), path.shifted(1.0).times_s.tolist(), path.wait_s
    ([4.0, 0.0], [1.0, 6.0, 8.0], 2.0)
    >>> TimedPath([[0.0, 0.0]], [0.0, 1.0])
    Traceback (most recent call last):
    ...
    ValueError: a timed path needs N times and N x 2 points, N >= 1
    """

    points: np.ndarray
    times_s: np.ndarray

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        times = np.asarray(self.times_s, dtype=float)
        if times.ndim != 1 or len(times) == 0 or points.shape != (len(times), 2):
            raise ValueError("a timed path needs N times and N x 2 points, N >= 1")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "times_s", times)

    @classmethod
    def flown(cls, points: np.ndarray, speed_mps: float, start_s: float = 0.0) -> TimedPath:
        """``points`` flown one after another at ``speed_mps`` from ``start_s``, no waits.

        >>> TimedPath.flown(np.array([[0.0, 0.0], [8.0, 0.0], [8.0, 6.0]]), 4.0).times_s.tolist()
        [0.0, 2.0, 3.5]
        """
        points = np.asarray(points, dtype=float)
        steps = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(0)
        return cls(points, start_s + np.concatenate([[0.0], np.cumsum(steps)]) / speed_mps)

    @property
    def start_s(self) -> float:
        """The time of its first point."""
        return float(self.times_s[0])

    @property
    def end_s(self) -> float:
        """The time of its last point."""
        return float(self.times_s[-1])

    @property
    def wait_s(self) -> float:
        """Time spent on zero-length segments (hovering)."""
        if len(self.points) < 2:
            return 0.0
        still = np.hypot(*np.diff(self.points, axis=0).T) == 0
        return float(np.diff(self.times_s)[still].sum())

    def position_at(self, t_s: float) -> np.ndarray:
        """Where it is at ``t_s`` (held at its ends outside its span)."""
        return np.array([np.interp(t_s, self.times_s, self.points[:, i]) for i in (0, 1)])

    def shifted(self, dt_s: float) -> TimedPath:
        """The same path flown ``dt_s`` seconds later."""
        return TimedPath(self.points, self.times_s + dt_s)

    def held_until(self, end_s: float) -> TimedPath:
        """The path holding its last point until ``end_s`` (itself where it ends no earlier)."""
        if end_s <= self.times_s[-1]:
            return self
        return TimedPath(np.vstack([self.points, self.points[-1]]), np.append(self.times_s, end_s))

    def between(self, start_s: float, end_s: float) -> TimedPath:
        """The part between two times (held at its ends beyond its span).

        >>> part = TimedPath([[0.0, 0.0], [10.0, 0.0]], [0.0, 10.0]).between(2, 5)
        >>> part.times_s.tolist(), part.points.tolist()
        ([2.0, 5.0], [[2.0, 0.0], [5.0, 0.0]])
        """
        times = self.times_s
        inside = (times > start_s) & (times < end_s)
        cut = np.concatenate([[start_s], times[inside], [end_s]]) if end_s > start_s else [start_s]
        cut = np.asarray(cut, dtype=float)
        xs = np.interp(cut, times, self.points[:, 0])
        ys = np.interp(cut, times, self.points[:, 1])
        return TimedPath(np.column_stack([xs, ys]), cut)
