"""Discs whose union contains a volume's outline, for planning around an intent without a path."""

from service.utm.volumes import Circle, Volume

__all__ = ["discs_covering"]


def discs_covering(volume: Volume, max_discs: int = 16) -> tuple[Circle, ...]:
    """At most ``max_discs`` discs whose union contains the volume's outline, as tight as practical.

    A circle volume is its own disc; a polygon is covered along the long axis of its minimum
    rotated rectangle.
    """
    raise NotImplementedError
