"""The small test town of the city tests: 600 x 400 m of 30 m blocks, and small windows."""

from __future__ import annotations

import shapely

from planner.city.config import CityConfig
from planner.core.types import Obstacle, ObstacleKind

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

# A town with heights, 600 x 200 m: a low shed (8 m) across the flight from (10, 100) to
# (590, 100), a tower (without end) reaching down from the north edge to y = 60, and a no-fly
# zone from 40 m up between them (from the south edge to y = 140). On the 50 m lattice both
# buildings cross window edges.
SHED = Obstacle("shed", shapely.box(150, 20, 250, 180), top_m=8.0)
TOWER = Obstacle("tower", shapely.box(375, 60, 425, 200))
HIGH_ZONE = Obstacle("zone", shapely.box(290, 0, 340, 140), ObstacleKind.NO_FLY, base_m=40.0)
RAISED = [SHED, TOWER, HIGH_ZONE]
RAISED_BOUNDS = (0.0, 0.0, 600.0, 200.0)
