"""The 4D volumes (F3548 Volume4D, in a map's local frame) that wholly contain a flown path.

Units: metres in the map's local frame (x east, y north), heights in metres above the map's
ground, times in UNIX seconds.
"""

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = [
    "Circle",
    "FlownPath",
    "Volume",
    "VolumeSettings",
    "reserved_area_time",
    "volumes_of_path",
]


@dataclass(frozen=True)
class Circle:
    """A disc in the map's local frame: its centre (metres) and radius."""

    x: float
    y: float
    radius_m: float


@dataclass(frozen=True)
class Volume:
    """One 4D volume: an outline (a polygon or a circle), a height band and a time window.

    ``outline`` holds the polygon's vertices (local metres, not closed), ``()`` when the
    volume is a ``circle``; exactly one of the two is given. ``lower_m``/``upper_m`` are metres
    above the map's ground, ``start_s``/``end_s`` UNIX seconds.
    """

    outline: tuple[tuple[float, float], ...]
    circle: Circle | None
    lower_m: float
    upper_m: float
    start_s: float
    end_s: float

    def __post_init__(self) -> None:
        if bool(self.outline) == (self.circle is not None):
            raise ValueError("a volume has exactly one of an outline and a circle")

    @property
    def vertex_count(self) -> int:
        """The polygon's vertices (F3548 counts them against OiMaxVertices); a circle is 1."""
        return 1 if self.circle is not None else len(self.outline)


@dataclass(frozen=True)
class VolumeSettings:
    """How much a path's volumes widen it, and how finely they cut it.

    ``max_volume_s`` is the longest stretch of flight one volume covers (longer when the
    vertex limit needs it); ``max_vertices`` is F3548's OiMaxVertices.
    """

    position_uncertainty_m: float = 2.0
    vertical_uncertainty_m: float = 5.0
    time_uncertainty_s: float = 5.0
    max_volume_s: float = 10.0
    max_vertices: int = 10_000


@dataclass(frozen=True)
class FlownPath:
    """A flight as it is planned: where (local metres), how high, and when.

    ``points_m`` is n x 2, ``heights_m`` and ``times_s`` are n long (times non-decreasing); the
    UAV moves linearly between samples, keeps ``reach_m`` (radius + safety distance) around
    itself, and holds at its last point until ``hold_until_s``.
    """

    points_m: npt.NDArray[np.float64]
    heights_m: npt.NDArray[np.float64]
    times_s: npt.NDArray[np.float64]
    reach_m: float
    hold_until_s: float


def volumes_of_path(path: FlownPath, settings: VolumeSettings) -> tuple[Volume, ...]:
    """Tight volumes whose union wholly contains the flight and its reach, at every instant.

    The flight is cut into stretches of at most ``settings.max_volume_s``; each stretch's
    outline is its polyline buffered by reach + position uncertainty (circumscribing the true
    discs), its band its heights widened by the vertical uncertainty (floored at 0), its window
    its times widened by the time uncertainty; the last holds until ``path.hold_until_s``.
    Neighbouring stretches merge until the total vertices are within ``settings.max_vertices``.
    """
    raise NotImplementedError


def reserved_area_time(volumes: tuple[Volume, ...]) -> float:
    """The exact measure (m^2 x s) of the volumes' union in (x, y, t), heights ignored."""
    raise NotImplementedError
