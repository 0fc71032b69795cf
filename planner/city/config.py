"""How a city map is cut: its coarse level, the windows of fine grid and the cache of them."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CityConfig"]


@dataclass(frozen=True)
class CityConfig:
    """The tuning of a city map (lengths in metres, sizes in cells or bytes).

    The coarse level has at most ``coarse_cells`` cells of at least ``min_coarse_m``. A fine
    window covers a stretch of the coarse route widened by ``band_m`` on every side, its edges
    on a lattice of ``tile_m`` (so nearby requests build the same windows; rounded up to whole
    corridor blocks, :attr:`planner.city.citymap.CityMap.tile_m`), and holds at most
    ``max_window_cells`` fine cells; where a window holds no path it is widened, each time
    doubling its band, at most ``widenings`` times. Built windows are kept, least recently
    used first out, within ``cache_bytes``.
    """

    coarse_cells: int = 4_000_000
    min_coarse_m: float = 4.0
    tile_m: float = 250.0
    band_m: float = 200.0
    max_window_cells: int = 4_000_000
    widenings: int = 3
    cache_bytes: int = 1 << 30
