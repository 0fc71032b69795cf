"""Whether 4D volumes meet, exactly: outlines within 1 cm, bands and windows overlapping."""

from collections.abc import Sequence
from dataclasses import dataclass

from service.utm.volumes import Volume

__all__ = ["PRECISION_M", "Extent", "VolumeConflict", "extent_of", "first_conflict", "volumes_meet"]

PRECISION_M = 0.01
"""Outlines closer than this (metres) meet."""

Extent = tuple[float, float, float, float, float, float]
"""(min_x, min_y, max_x, max_y, start_s, end_s) of a set of volumes."""


@dataclass(frozen=True)
class VolumeConflict:
    """Volume ``mine`` of the first set meets volume ``theirs`` of the second during a window."""

    mine: int
    theirs: int
    start_s: float
    end_s: float


def volumes_meet(a: Volume, b: Volume) -> bool:
    """Whether two volumes meet: windows and bands overlap as open intervals, outlines within 1 cm.

    Touching windows (one ends when the other starts) and touching bands do not conflict.
    """
    raise NotImplementedError


def first_conflict(mine: Sequence[Volume], theirs: Sequence[Volume]) -> VolumeConflict | None:
    """The first (lowest ``mine``, then ``theirs``) pair of volumes that meet, or None."""
    raise NotImplementedError


def extent_of(volumes: Sequence[Volume]) -> Extent:
    """The box (local metres) and window (UNIX seconds) that hold every volume."""
    raise NotImplementedError
