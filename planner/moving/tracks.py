"""Moving obstacles as tracks: an id, a radius and piecewise-linear motion in time.

A track is given by time-stamped samples (seconds from the UAV's departure, positions in metres
in the map's local frame). Between samples it moves linearly; before the first sample it holds
the first position; after the last it goes on at ``velocity_after_mps`` (by default the last
segment's velocity, zero for a single sample or when the last two samples share a position,
which is how a finished plan "holds" at its goal). A track may fly in a band of heights,
``z_min_m`` to ``z_max_m`` above ground (by default every height: it meets a UAV at any level).

>>> heli = Track.from_samples("heli-1", 5.0, [(0.0, (120.0, 40.0)), (30.0, (120.0, 340.0))])
>>> heli.position_at(15.0).tolist(), heli.position_at(40.0).tolist()
([120.0, 190.0], [120.0, 440.0])
>>> heli.position_at([-5.0, 0.0, 3.0]).tolist()
[[120.0, 40.0], [120.0, 40.0], [120.0, 70.0]]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import NoReturn

import numpy as np

from planner.core.errors import InvalidTrackError

__all__ = ["Track"]

Sample = tuple[float, Sequence[float]]


def _frozen(values: np.ndarray) -> np.ndarray:
    values = np.array(values, dtype=float)
    values.setflags(write=False)
    return values


@dataclass(frozen=True, eq=False)
class Track:
    """One moving obstacle: ``times_s`` (N, strictly increasing), ``positions_m`` (N x 2).

    Build it with :meth:`from_samples` or :meth:`constant_velocity`, which validate; the
    arrays are read-only. ``z_min_m`` and ``z_max_m`` are the heights it flies between
    (metres above ground; by default from the ground up without end).
    """

    id: str
    radius_m: float
    times_s: np.ndarray
    positions_m: np.ndarray
    velocity_after_mps: np.ndarray
    z_min_m: float = 0.0
    z_max_m: float = math.inf

    def __post_init__(self) -> None:
        _validate(self)

    @classmethod
    def from_samples(
        cls,
        id: str,
        radius_m: float,
        samples: Sequence[Sample],
        *,
        velocity_after_mps: Sequence[float] | None = None,
        z_min_m: float = 0.0,
        z_max_m: float = math.inf,
    ) -> Track:
        """A track through ``(t_s, (x, y))`` samples; raises :class:`InvalidTrackError`.

        ``velocity_after_mps`` overrides the velocity after the last sample; ``z_min_m`` and
        ``z_max_m`` give its band of heights.

        >>> Track.from_samples("bird", 0.3, [(1.0, (0, 0)), (1.0, (1, 1))])
        Traceback (most recent call last):
        ...
        planner.core.errors.InvalidTrackError: track 'bird': sample times must be ...
        """
        if len(samples) == 0:
            raise InvalidTrackError(
                f"track {id!r} has no samples", obstacle_id=str(id), reason="empty"
            )
        try:
            times = np.array([float(t) for t, _ in samples])
            positions = np.array([[float(v) for v in p] for _, p in samples])
        except (TypeError, ValueError) as error:
            raise InvalidTrackError(
                f"track {id!r}: every sample must be (t, (x, y)) numbers",
                obstacle_id=str(id),
                reason="bad_shape",
            ) from error
        if positions.ndim != 2 or positions.shape[1] != 2:
            raise InvalidTrackError(
                f"track {id!r}: every position must be two numbers",
                obstacle_id=str(id),
                reason="bad_shape",
            )
        if velocity_after_mps is None:
            velocity = _last_velocity(times, positions)
        else:
            velocity = np.array([float(v) for v in velocity_after_mps])
        return cls(
            str(id),
            float(radius_m),
            _frozen(times),
            _frozen(positions),
            _frozen(velocity),
            float(z_min_m),
            float(z_max_m),
        )

    @classmethod
    def constant_velocity(
        cls,
        id: str,
        radius_m: float,
        t_s: float,
        position: Sequence[float],
        velocity: Sequence[float],
        *,
        z_min_m: float = 0.0,
        z_max_m: float = math.inf,
    ) -> Track:
        """A track at ``position`` at time ``t_s`` moving at ``velocity`` (m/s) ever after.

        Before ``t_s`` it holds ``position``; ``z_min_m`` and ``z_max_m`` give its band.

        >>> uav = Track.constant_velocity("uav-7", 0.5, 0.0, (300.0, 80.0), (-4.0, 0.0))
        >>> uav.position_at(2.5).tolist()
        [290.0, 80.0]
        """
        return cls.from_samples(
            id,
            radius_m,
            [(t_s, position)],
            velocity_after_mps=velocity,
            z_min_m=z_min_m,
            z_max_m=z_max_m,
        )

    @property
    def start_s(self) -> float:
        """Time of the first sample."""
        return float(self.times_s[0])

    @property
    def end_s(self) -> float:
        """Time of the last sample (constant velocity after it)."""
        return float(self.times_s[-1])

    @property
    def max_speed_mps(self) -> float:
        """The fastest the obstacle ever moves (over its segments and after the last sample)."""
        speeds = [float(np.hypot(*self.velocity_after_mps))]
        if len(self.times_s) > 1:
            steps = np.hypot(*np.diff(self.positions_m, axis=0).T) / np.diff(self.times_s)
            speeds.append(float(steps.max()))
        return max(speeds)

    def position_at(self, t: float | Sequence[float] | np.ndarray) -> np.ndarray:
        """Position (2,) at a time, or positions (N x 2) at an array of times."""
        times = np.asarray(t, dtype=float)
        flat = np.atleast_1d(times)
        x = np.interp(flat, self.times_s, self.positions_m[:, 0])
        y = np.interp(flat, self.times_s, self.positions_m[:, 1])
        beyond = np.maximum(flat - self.times_s[-1], 0.0)
        points = np.column_stack([x, y]) + beyond[:, None] * self.velocity_after_mps
        return points[0] if times.ndim == 0 else points

    def velocity_at(self, t: float) -> np.ndarray:
        """Velocity (2,) in m/s at time ``t`` (of the segment that starts at or before ``t``).

        >>> Track.from_samples("a", 1.0, [(0, (0, 0)), (2, (4, 0))]).velocity_at(1.0).tolist()
        [2.0, 0.0]
        """
        if t < self.times_s[0]:
            return np.zeros(2)
        k = int(np.searchsorted(self.times_s, t, side="right")) - 1
        if k >= len(self.times_s) - 1:
            return np.array(self.velocity_after_mps)
        step = self.positions_m[k + 1] - self.positions_m[k]
        return step / (self.times_s[k + 1] - self.times_s[k])

    def observed_until(self, t: float) -> Track:
        """What a UAV has seen of this obstacle by time ``t``, predicted onwards.

        The samples before ``t`` and the position at ``t`` (it is watched up to now); after
        ``t`` it goes on at the velocity of the last two of those (at rest with only one), so a
        turn or a stop after ``t`` is a surprise.

        >>> turn = Track.from_samples("t", 1.0, [(0, (0, 0)), (10, (10, 0)), (20, (10, 10))])
        >>> seen = turn.observed_until(5.0)
        >>> seen.times_s.tolist(), seen.position_at(20.0).tolist()
        ([0.0, 5.0], [20.0, 0.0])
        >>> turn.observed_until(-1.0).position_at(50.0).tolist()
        [0.0, 0.0]
        """
        t = float(t)
        before = self.times_s < t
        times = np.append(self.times_s[before], t)
        positions = np.vstack([self.positions_m[before], self.position_at(t)])
        velocity = np.zeros(2) if len(times) == 1 else self.velocity_at(float(times[-2]))
        return replace(
            self,
            times_s=_frozen(times),
            positions_m=_frozen(positions),
            velocity_after_mps=_frozen(velocity),
        )

    def shifted(self, dt_s: float) -> Track:
        """The same motion with every time moved by ``dt_s`` (a plan re-based in time)."""
        return replace(self, times_s=_frozen(self.times_s + dt_s))


def _last_velocity(times: np.ndarray, positions: np.ndarray) -> np.ndarray:
    if len(times) < 2 or not times[-1] > times[-2]:
        return np.zeros(2)  # bad times are reported by the validation
    return (positions[-1] - positions[-2]) / (times[-1] - times[-2])


def _validate(track: Track) -> None:
    def fail(message: str, reason: str) -> NoReturn:
        raise InvalidTrackError(
            f"track {track.id!r}: {message}", obstacle_id=track.id, reason=reason
        )

    times, positions = track.times_s, track.positions_m
    shaped = positions.shape == (len(times), 2) and track.velocity_after_mps.shape == (2,)
    if times.ndim != 1 or not shaped:
        fail("samples must be times with (x, y) positions and a 2-d velocity", "bad_shape")
    if len(times) == 0:
        fail("it has no samples", "empty")
    values = np.concatenate([times, positions.ravel(), track.velocity_after_mps])
    if not (np.isfinite(values).all() and math.isfinite(track.radius_m)):
        fail("every time, position, velocity and the radius must be finite", "not_finite")
    if not track.radius_m > 0:
        fail(f"the radius must be positive, got {track.radius_m:g}", "radius_not_positive")
    if len(times) > 1 and not (np.diff(times) > 0).all():
        fail("sample times must be strictly increasing", "times_not_increasing")
    low, high = track.z_min_m, track.z_max_m
    if not (math.isfinite(low) and low >= 0 and high > low):  # NaN fails too
        fail(
            f"its band of heights must run from a finite z_min_m >= 0 up to a higher z_max_m, "
            f"got {low:g} m to {high:g} m",
            "bad_band",
        )
