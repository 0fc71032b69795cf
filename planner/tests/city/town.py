"""The small test town of the city tests: 600 x 400 m of 30 m blocks, and small windows."""

from __future__ import annotations

import shapely

from planner.city.config import CityConfig

# 600 x 400 m of 30 m blocks on a 45 m pitch: streets 15 m wide, a few blocks missing.
BLOCKS = [
    shapely.box(x, y, x + 30, y + 30)
    for x in range(10, 580, 45)
    for y in range(10, 380, 45)
    if (x // 45 + 2 * (y // 45)) % 7 != 3
]
BOUNDS = (0.0, 0.0, 600.0, 400.0)
# Windows of at most 40,000 cells on a 50 m lattice: a crossing of the town takes several.
SMALL_WINDOWS = CityConfig(tile_m=50.0, band_m=40.0, max_window_cells=40_000)
