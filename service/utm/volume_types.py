"""A 4D volume's types: its outline (a polygon or a circle), heights, window, box and shape.

Units: metres in the map's local frame (x east, y north), heights in metres above the map's
ground, times in UNIX seconds. Volumes made from a flown path are :mod:`service.utm.volumes`.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt
import shapely

__all__ = ["CIRCLE_QUAD_SEGMENTS", "Circle", "Volume", "prime", "prime_boxes", "primed", "shape_of"]

CIRCLE_QUAD_SEGMENTS = 64
"""Segments per quarter of the polygon that stands for a circle in an area (0.03 % short)."""


@dataclass(frozen=True)
class Circle:
    """A disc in the map's local frame: its centre (metres) and radius."""

    x: float
    y: float
    radius_m: float


@dataclass(frozen=True, slots=True)
class Volume:
    """One 4D volume: an outline (a polygon or a circle), a height band and a time window.

    ``outline`` holds the polygon's vertices (local metres, counter-clockwise, not closed),
    ``()`` when the volume is a ``circle``; exactly one of the two is given. ``lower_m`` and
    ``upper_m`` are metres above the map's ground, ``start_s`` and ``end_s`` UNIX seconds.
    """

    outline: tuple[tuple[float, float], ...]
    circle: Circle | None
    lower_m: float
    upper_m: float
    start_s: float
    end_s: float
    # made once, on first use or by :func:`prime` / :func:`prime_boxes` (slots, not a __dict__: the
    # collector scans one object fewer per volume kept)
    _box: tuple[float, float, float, float] | None = field(
        default=None, init=False, repr=False, compare=False
    )
    _shape: shapely.Geometry | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if bool(self.outline) == (self.circle is not None):
            raise ValueError("a volume has exactly one of an outline and a circle")
        if self.outline and len(self.outline) < 3:
            raise ValueError("an outline needs at least three vertices")

    def delayed(self, delay_s: float) -> "Volume":
        """The same volume ``delay_s`` later: its box and shape are kept (the outline is the same).

        >>> square = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
        >>> volume = Volume(square, None, 0.0, 10.0, 5.0, 9.0)
        >>> shape = volume.shape  # made once
        >>> later = volume.delayed(2.0)
        >>> (later.start_s, later.end_s), later.shape is shape
        ((7.0, 11.0), True)
        """
        moved = replace(self, start_s=self.start_s + delay_s, end_s=self.end_s + delay_s)
        object.__setattr__(moved, "_box", self._box)
        object.__setattr__(moved, "_shape", self._shape)
        return moved

    @property
    def vertex_count(self) -> int:
        """The polygon's vertices (F3548 counts them against OiMaxVertices); a circle is 1."""
        return 1 if self.circle is not None else len(self.outline)

    @property
    def box(self) -> tuple[float, float, float, float]:
        """The outline's (min_x, min_y, max_x, max_y), worked out once."""
        if self._box is None:
            object.__setattr__(self, "_box", self._bounding_box())
        assert self._box is not None
        return self._box

    def _bounding_box(self) -> tuple[float, float, float, float]:
        if self.circle is not None:
            x, y, r = self.circle.x, self.circle.y, self.circle.radius_m
            return (x - r, y - r, x + r, y + r)
        xs = [x for x, _ in self.outline]
        ys = [y for _, y in self.outline]
        return (min(xs), min(ys), max(xs), max(ys))

    @property
    def shape(self) -> shapely.Geometry:
        """The outline as a shapely polygon (a circle: a fine polygon within it), made once."""
        if self._shape is None:
            object.__setattr__(self, "_shape", self._made_shape())
        return self._shape

    def _made_shape(self) -> shapely.Geometry:
        if self.circle is not None:
            centre = shapely.Point(self.circle.x, self.circle.y)
            return centre.buffer(self.circle.radius_m, quad_segs=CIRCLE_QUAD_SEGMENTS)
        return shapely.Polygon(self.outline)


def primed(volumes: Sequence[Volume]) -> Sequence[Volume]:
    """The volumes, each polygon's shape and box made now, all in one call (see :class:`Volume`).

    A shape made one at a time costs shapely's constructor each (about 60 us).
    """
    cold = [v for v in volumes if v.circle is None and v._shape is None]
    if cold:
        vertices = np.array([point for v in cold for point in v.outline], dtype=float)
        owners = np.repeat(np.arange(len(cold)), [len(v.outline) for v in cold])
        prime(cold, vertices, owners)
    return volumes


def prime(
    volumes: Sequence[Volume], vertices: npt.NDArray[np.float64], owners: npt.NDArray[np.intp]
) -> None:
    """Store each volume's shape and box, from its vertices (unclosed rows of ``vertices``)."""
    prime_boxes(volumes, vertices, owners)
    shapes = shapely.polygons(shapely.linearrings(vertices, indices=owners))  # closes each ring
    for volume, shape in zip(volumes, shapes, strict=True):
        object.__setattr__(volume, "_shape", shape)


def prime_boxes(
    volumes: Sequence[Volume], vertices: npt.NDArray[np.float64], owners: npt.NDArray[np.intp]
) -> None:
    """Store each volume's box only, from its vertices: its shape is made when first needed.

    A stored intent read back keeps its volumes' boxes, which every check sifts by; its shapes
    are made only for the few volumes whose boxes meet another's (:func:`primed`).
    """
    starts = np.flatnonzero(np.r_[True, owners[1:] != owners[:-1]])
    lows = np.minimum.reduceat(vertices, starts).tolist()
    highs = np.maximum.reduceat(vertices, starts).tolist()
    for volume, low, high in zip(volumes, lows, highs, strict=True):
        object.__setattr__(volume, "_box", (low[0], low[1], high[0], high[1]))


def shape_of(volume: Volume) -> shapely.Geometry:
    """The volume's outline as a shapely polygon (a circle: a fine polygon within it)."""
    return volume.shape
