"""The discs that cover a volume's outline contain all of it, and not much more."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from service.utm import Circle, FlownPath, Volume, VolumeSettings, discs_covering, volumes_of_path
from service.utm.volume_types import shape_of


def _uncovered(outline: shapely.Polygon, discs: tuple[Circle, ...]) -> list[tuple[float, float]]:
    """Boundary points (every 5 cm) and fine-grid points of the outline that no disc holds."""
    boundary = shapely.get_coordinates(outline.exterior.segmentize(0.05))
    x0, y0, x1, y1 = outline.bounds
    grid = np.stack(np.meshgrid(np.linspace(x0, x1, 60), np.linspace(y0, y1, 60)), -1)
    inside = grid.reshape(-1, 2)[shapely.contains_xy(outline, *grid.reshape(-1, 2).T)]
    points = np.vstack([boundary, inside])
    centres = np.array([(d.x, d.y) for d in discs])
    radii = np.array([d.radius_m for d in discs])
    gaps = np.hypot(*(points[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)) - radii
    return [tuple(p) for p in points[np.all(gaps > 0, axis=1)]]


def _outlines() -> list[shapely.Polygon]:
    rng = np.random.default_rng(9)
    shapes = [shapely.box(0, 0, 100, 6), shapely.box(0, 0, 5, 5), shapely.box(0, 0, 1, 400)]
    shapes.append(shapely.Polygon([(0, 0), (60, 0), (60, 60), (50, 60), (50, 10), (0, 10)]))
    for _ in range(6):  # random flights' stretches: bent, long and round-ended
        turns = np.cumsum(rng.uniform(-40, 40, size=(6, 2)), axis=0)
        times = np.arange(6) * 10.0
        path = FlownPath(turns, np.full(6, 30.0), times, 1.1, times[-1])
        (volume, *_) = volumes_of_path(path, VolumeSettings(max_volume_s=1e6))
        shapes.append(shape_of(volume))
    return shapes


@pytest.mark.parametrize("outline", _outlines(), ids=lambda shape: f"{shape.area:.0f}m2")
@pytest.mark.parametrize("max_discs", [1, 4, 16])
def test_the_discs_cover_the_whole_outline(outline, max_discs):
    volume = Volume(tuple(outline.exterior.coords)[:-1], None, 0, 50, 0, 10)
    discs = discs_covering(volume, max_discs=max_discs)
    assert 1 <= len(discs) <= max_discs
    assert _uncovered(outline, discs) == []
    # a disc's 1024-gon falls short of it by r (1 - cos(pi / 1024)) < 5e-6 r: made up for here
    fine = [shapely.Point(d.x, d.y).buffer(d.radius_m * (1 + 5e-6), 256) for d in discs]
    assert outline.difference(shapely.union_all(fine)).area <= 1e-9 * outline.area


def test_a_long_stretch_is_covered_tightly():
    stretch = shapely.box(0, -3, 100, 3)
    discs = discs_covering(Volume(tuple(stretch.exterior.coords)[:-1], None, 0, 50, 0, 10))
    area = sum(math.pi * d.radius_m**2 for d in discs)
    assert len(discs) == 16
    assert area <= 1.6 * stretch.area  # one disc around the whole would be 13 times as much
    (one,) = discs_covering(Volume(tuple(stretch.exterior.coords)[:-1], None, 0, 50, 0, 10), 1)
    assert one.radius_m == pytest.approx(math.hypot(50, 3))


def test_a_circle_is_its_own_cover():
    disc = Circle(3, 4, 5)
    assert discs_covering(Volume((), disc, 0, 50, 0, 10)) == (disc,)
    with pytest.raises(ValueError, match="at least 1"):
        discs_covering(Volume((), disc, 0, 50, 0, 10), max_discs=0)
