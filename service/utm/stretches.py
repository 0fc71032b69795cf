"""A flown path cut by time into stretches of flight, each the samples one volume covers.

A stretch is a run of the path's samples (with samples interpolated at its ends), so the
piecewise-linear motion between its first and last instants is the polyline of its points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from service.utm.volumes import FlownPath

__all__ = ["Stretch", "cut_into_stretches", "merged_neighbours"]

Floats = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Stretch:
    """The samples of one stretch: points (k x 2 metres), heights (k), its first and last time.

    ``holds_until_end`` marks the stretch that ends with the hold at the path's last point;
    ``flight_end_s`` is when the flight reached that point.
    """

    points_m: Floats
    heights_m: Floats
    start_s: float
    end_s: float
    holds_until_end: bool
    flight_end_s: float

    @property
    def is_still(self) -> bool:
        """Whether the UAV stays at one point and one height all through the stretch."""
        return bool(np.all(self.points_m == self.points_m[0])) and bool(
            np.all(self.heights_m == self.heights_m[0])
        )


def cut_into_stretches(path: FlownPath, max_stretch_s: float) -> list[Stretch]:
    """The flight cut into equal stretches of at most ``max_stretch_s``, then the hold.

    Neighbouring stretches that stay at one same point and height (a wait, the hold) are one.
    """
    times = np.asarray(path.times_s, dtype=float)
    points = np.asarray(path.points_m, dtype=float)
    heights = np.asarray(path.heights_m, dtype=float)
    first, last = float(times[0]), float(times[-1])
    pieces = max(1, math.ceil((last - first) / max_stretch_s - 1e-9))
    bounds = first + (last - first) * np.arange(pieces + 1) / pieces
    bounds[-1] = last
    times, points, heights = _with_samples_at(bounds[1:-1], times, points, heights)
    stretches = []
    for k in range(pieces):
        lo = int(np.searchsorted(times, bounds[k], side="left"))
        hi = int(np.searchsorted(times, bounds[k + 1], side="right"))
        stretches.append(
            Stretch(
                points[lo:hi], heights[lo:hi], float(times[lo]), float(times[hi - 1]), False, last
            )
        )
    if path.hold_until_s > last:
        hold = Stretch(points[-1:], heights[-1:], last, float(path.hold_until_s), True, last)
        stretches.append(hold)
    return _still_ones_joined(stretches)


def merged_neighbours(stretches: list[Stretch]) -> list[Stretch]:
    """Each pair of neighbouring stretches (first and second, third and fourth, ...) as one."""
    return [
        _joined(stretches[k], stretches[k + 1]) if k + 1 < len(stretches) else stretches[k]
        for k in range(0, len(stretches), 2)
    ]


def _joined(a: Stretch, b: Stretch) -> Stretch:
    return replace(
        b,
        points_m=np.concatenate([a.points_m, b.points_m]),
        heights_m=np.concatenate([a.heights_m, b.heights_m]),
        start_s=a.start_s,
    )


def _still_ones_joined(stretches: list[Stretch]) -> list[Stretch]:
    joined = [stretches[0]]
    for stretch in stretches[1:]:
        previous = joined[-1]
        same_place = np.array_equal(previous.points_m[0], stretch.points_m[0]) and (
            previous.heights_m[0] == stretch.heights_m[0]
        )
        if previous.is_still and stretch.is_still and same_place:
            joined[-1] = _joined(previous, stretch)
        else:
            joined.append(stretch)
    return joined


def _with_samples_at(
    at_s: Floats, times: Floats, points: Floats, heights: Floats
) -> tuple[Floats, Floats, Floats]:
    """The samples with the motion's position added at each time of ``at_s`` not sampled."""
    new = at_s[~np.isin(at_s, times)]
    if len(new) == 0:
        return times, points, heights
    x = np.interp(new, times, points[:, 0])
    y = np.interp(new, times, points[:, 1])
    z = np.interp(new, times, heights)
    all_times = np.concatenate([times, new])
    order = np.argsort(all_times, kind="stable")
    all_points = np.vstack([points, np.column_stack([x, y])])
    return all_times[order], all_points[order], np.concatenate([heights, z])[order]
