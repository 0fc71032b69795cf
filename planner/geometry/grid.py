"""The grid: world <-> cell conversion (rasterising polygons onto it is in ``raster``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planner.core.errors import InvalidMapError, MapTooLargeError
from planner.core.types import Bounds

__all__ = ["Bounds", "Grid"]


@dataclass(frozen=True)
class Grid:
    """A regular grid over the bounds, of square cells ``resolution_m`` wide.

    Cell ``(row, col)`` has its centre at
    ``(min_x + (col + 0.5) * resolution_m, min_y + (row + 0.5) * resolution_m)``.
    Rows grow northwards (with y), columns eastwards (with x).

    >>> grid = Grid.over(Bounds(0, 0, 10, 4), resolution_m=1.0)
    >>> grid.shape
    (4, 10)
    >>> grid.cell_of(2.7, 0.2)
    (0, 2)
    >>> grid.center_of(0, 2)
    (2.5, 0.5)
    """

    min_x: float
    min_y: float
    resolution_m: float
    rows: int
    cols: int

    @classmethod
    def over(cls, bounds: Bounds, resolution_m: float, max_cells: int | None = None) -> Grid:
        """The grid that covers ``bounds`` with square cells of ``resolution_m``."""
        if not (math.isfinite(resolution_m) and resolution_m > 0):
            raise InvalidMapError(f"resolution must be a positive number, got {resolution_m}")
        cols = max(1, math.ceil(bounds.width_m / resolution_m - 1e-9))
        rows = max(1, math.ceil(bounds.height_m / resolution_m - 1e-9))
        if max_cells is not None and rows * cols > max_cells:
            raise MapTooLargeError(rows * cols, max_cells)
        return cls(bounds.min_x, bounds.min_y, float(resolution_m), rows, cols)

    def padded(self, cells: int) -> Grid:
        """The same grid grown by ``cells`` on every side (cell (cells, cells) is our (0, 0)).

        >>> Grid.over(Bounds(0, 0, 10, 4), resolution_m=1.0).padded(2).shape
        (8, 14)
        """
        res = self.resolution_m
        return Grid(
            self.min_x - cells * res,
            self.min_y - cells * res,
            res,
            self.rows + 2 * cells,
            self.cols + 2 * cells,
        )

    @property
    def frame(self) -> tuple[float, float, float]:
        """``(min_x, min_y, resolution_m)``: what a kernel needs to turn points into cells."""
        return (self.min_x, self.min_y, self.resolution_m)

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (self.rows, self.cols)

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The cell that contains a world point (clamped to the grid)."""
        col = min(max(math.floor((x - self.min_x) / self.resolution_m), 0), self.cols - 1)
        row = min(max(math.floor((y - self.min_y) / self.resolution_m), 0), self.rows - 1)
        return (int(row), int(col))

    def center_of(self, row: int, col: int) -> tuple[float, float]:
        """The world point at the centre of a cell."""
        return (
            self.min_x + (col + 0.5) * self.resolution_m,
            self.min_y + (row + 0.5) * self.resolution_m,
        )

    def centers_of(self, cells: np.ndarray) -> np.ndarray:
        """World points (N x 2) at the centres of cells given as (N x 2) ``(row, col)``."""
        cells = np.asarray(cells)
        x = self.min_x + (cells[:, 1] + 0.5) * self.resolution_m
        y = self.min_y + (cells[:, 0] + 0.5) * self.resolution_m
        return np.column_stack([x, y])

    def window(self, bbox: Sequence[float], margin_m: float) -> tuple[slice, slice]:
        """Row and column slices of the cells whose centres may lie within ``margin_m`` of a box."""
        min_x, min_y, max_x, max_y = bbox
        res = self.resolution_m
        col0 = max(0, math.floor((min_x - margin_m - self.min_x) / res - 0.5))
        col1 = min(self.cols, math.ceil((max_x + margin_m - self.min_x) / res + 0.5))
        row0 = max(0, math.floor((min_y - margin_m - self.min_y) / res - 0.5))
        row1 = min(self.rows, math.ceil((max_y + margin_m - self.min_y) / res + 0.5))
        return slice(row0, max(row0, row1)), slice(col0, max(col0, col1))
