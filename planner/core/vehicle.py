"""The vehicle's settings as frozen dataclasses: its size, speed and vertical envelope."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["AltitudeConfig", "UAVConfig"]

_DEFAULT_CRUISE_M = 30.0


@dataclass(frozen=True)
class AltitudeConfig:
    """The vehicle's vertical envelope, metres above ground and metres per second.

    It cruises at one level within ``[min_m, max_m]``, by preference ``cruise_m`` (``None``:
    30 m held within the band), climbs at ``climb_mps`` and descends at ``descent_mps``
    (PX4's automatic-mode defaults, 3 and 1.5), and passes over or under an obstacle only
    with ``vertical_clearance_m`` between them. The band's defaults: 20 m (above trees and
    street furniture) to 120 m (the EU open category's ceiling).

    >>> AltitudeConfig().preferred_cruise_m, AltitudeConfig(min_m=40).preferred_cruise_m
    (30.0, 40.0)
    >>> AltitudeConfig(min_m=50, max_m=40)
    Traceback (most recent call last):
    ...
    ValueError: altitude: min_m 50 must not be above max_m 40
    """

    min_m: float = 20.0
    max_m: float = 120.0
    cruise_m: float | None = None
    climb_mps: float = 3.0
    descent_mps: float = 1.5
    vertical_clearance_m: float = 5.0

    def __post_init__(self) -> None:
        values = (self.min_m, self.max_m, self.climb_mps, self.descent_mps)
        if not all(math.isfinite(v) for v in (*values, self.vertical_clearance_m)):
            raise ValueError("altitude: every value must be a finite number")
        if self.min_m < 0 or self.vertical_clearance_m < 0:
            raise ValueError("altitude: min_m and vertical_clearance_m must not be negative")
        if self.min_m > self.max_m:
            raise ValueError(
                f"altitude: min_m {self.min_m:g} must not be above max_m {self.max_m:g}"
            )
        if self.climb_mps <= 0 or self.descent_mps <= 0:
            raise ValueError("altitude: climb_mps and descent_mps must be above 0")
        cruise = self.cruise_m
        if cruise is not None and not (self.min_m <= cruise <= self.max_m):
            raise ValueError(f"altitude: cruise_m {cruise:g} must lie within [min_m, max_m]")

    @property
    def preferred_cruise_m(self) -> float:
        """The level it prefers: ``cruise_m``, else 30 m held within the band."""
        if self.cruise_m is not None:
            return float(self.cruise_m)
        return float(min(max(_DEFAULT_CRUISE_M, self.min_m), self.max_m))

    def vertical_s(self, from_m: float, to_m: float) -> float:
        """Seconds to climb or descend from one height to another.

        >>> AltitudeConfig().vertical_s(0, 30), AltitudeConfig().vertical_s(30, 0)
        (10.0, 20.0)
        """
        rise = to_m - from_m
        return rise / self.climb_mps if rise >= 0 else -rise / self.descent_mps


@dataclass(frozen=True)
class UAVConfig:
    """The vehicle: its radius, cruise speed and the extra safety distance it keeps.

    The required clearance from every obstacle is ``radius_m + safety_distance_m``; from a
    moving obstacle the centres must stay ``radius_m + safety_distance_m`` plus its radius
    apart. ``can_hover`` (a multirotor) lets a time-aware plan wait in place. ``altitude``
    (:class:`AltitudeConfig`) makes a plan without moving obstacles a plan at a level, over
    and under what the level clears (:mod:`planner.static.levels`); ``None`` plans flat, every
    obstacle a wall at every height, as before heights.

    >>> UAVConfig().required_clearance_m
    1.1
    """

    radius_m: float = 0.5
    speed_mps: float = 4.0
    safety_distance_m: float = 0.6
    can_hover: bool = True
    altitude: AltitudeConfig | None = None

    @property
    def required_clearance_m(self) -> float:
        """Smallest allowed distance between the UAV's centre and an obstacle."""
        return round(self.radius_m + self.safety_distance_m, 12)
