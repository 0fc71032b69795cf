"""The cruise levels a fleet's mission may be moved to: its envelope's, a fixed step apart.

A mission cruising at its preferred height may, when its solo plan conflicts, fly the same
plan at another level of its envelope (``uav.altitude``: ``min_m`` to ``max_m``): the levels
``level_step_m`` apart from its own cruise, above and below, the nearest first (below first
on a tie), as the airspace's suggestions try them.
"""

from __future__ import annotations

from planner.core.vehicle import AltitudeConfig

__all__ = ["other_levels"]


def other_levels(altitude: AltitudeConfig, step_m: float) -> list[float]:
    """The levels of the envelope ``step_m`` apart from its preferred cruise, nearest first.

    >>> other_levels(AltitudeConfig(min_m=20, max_m=80, cruise_m=40), 15.0)
    [25.0, 55.0, 70.0]
    >>> other_levels(AltitudeConfig(min_m=30, max_m=40, cruise_m=30), 15.0)
    []
    """
    cruise = altitude.preferred_cruise_m
    below = int((cruise - altitude.min_m) // step_m)
    above = int((altitude.max_m - cruise) // step_m)
    levels = [cruise - k * step_m for k in range(1, below + 1)]
    levels += [cruise + k * step_m for k in range(1, above + 1)]
    return sorted(levels, key=lambda level: (abs(level - cruise), level))
