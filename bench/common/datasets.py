"""Locating and loading the shared benchmark data (Moving AI street maps, Hamburg footprints).

The data lives beside the project in ``../shared/benchmarks`` (override with the environment
variable ``SKYROUTE_BENCH_DATA``); it is read in place, never copied into the project.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from planner import (
    LocalFrame,
    Obstacle,
    Scenario,
    obstacles_from_geojson,
    parse_map,
    parse_scenarios,
)

__all__ = [
    "HAMBURG_DATASETS",
    "Footprints",
    "MovingAIMap",
    "data_root",
    "load_footprints",
    "load_movingai",
    "movingai_maps",
    "required_data_root",
]

HAMBURG_DATASETS = {
    "hamburg_1km2": "footprints/hamburg_city_osm/1km2/1km2.geojson",
    "hamburg_2km2": "footprints/hamburg_city_osm/2km2/2km2.geojson",
    "hamburg_stellingen": "footprints/hamburg_stellingen_osm/germany-hh-stellingen-mid.geojson",
    "hamburg_jungfernstieg": "footprints/hamburg_jungfernstieg_osm/obstacles.geojson",
}


def data_root() -> Path | None:
    """The benchmark data folder, or None when it is not there."""
    configured = os.environ.get("SKYROUTE_BENCH_DATA")
    root = (
        Path(configured)
        if configured
        else Path(__file__).resolve().parents[3] / "shared" / "benchmarks"
    )
    return root if root.is_dir() else None


NO_DATA = "benchmark data not found: put it at ../shared/benchmarks or set SKYROUTE_BENCH_DATA"


def needed_data_root() -> Path:
    """The benchmark data folder; where it is not there, a command exits 2 saying so."""
    root = data_root()
    if root is None:
        print(NO_DATA, file=sys.stderr)
        raise SystemExit(2)
    return root


@dataclass(frozen=True)
class MovingAIMap:
    """One Moving AI map: its name, free-cell mask and scenarios."""

    name: str
    free: np.ndarray
    scenarios: list[Scenario]


def required_data_root() -> Path:
    """The shared data folder for a bench command, else its exit with the reason."""
    root = data_root()
    if root is None:
        raise SystemExit("no shared benchmark data (../shared/benchmarks)")
    return root


def movingai_maps(root: Path, size: int) -> list[Path]:
    """The ``.map`` files of one size (256, 512 or 1024) that have a scenario file."""
    folder = root / "movingai" / "street" / str(size)
    return sorted(p for p in folder.glob("*.map") if p.with_suffix(".map.scen").exists())


def load_movingai(map_path: Path) -> MovingAIMap:
    """Parse a map and its scenarios."""
    free = parse_map(map_path.read_text())
    scenarios = parse_scenarios(map_path.with_suffix(".map.scen").read_text())
    return MovingAIMap(map_path.stem, free, scenarios)


def _is_building(feature: Mapping[str, Any]) -> bool:
    return bool((feature.get("properties") or {}).get("building"))


@dataclass(frozen=True)
class Footprints:
    """Building footprints of a district in a local metric frame, with their extent."""

    name: str
    obstacles: list[Obstacle]
    bounds: tuple[float, float, float, float]
    frame: LocalFrame


def load_footprints(root: Path, name: str = "hamburg_1km2", margin_m: float = 5.0) -> Footprints:
    """The building polygons of a Hamburg dataset, projected to metres around its centre."""
    collection = json.loads((root / HAMBURG_DATASETS[name]).read_text())
    obstacles, frame = obstacles_from_geojson(collection, keep=_is_building)
    min_x, min_y, max_x, max_y = shapely.total_bounds([o.geometry for o in obstacles])
    bounds = (min_x - margin_m, min_y - margin_m, max_x + margin_m, max_y + margin_m)
    return Footprints(name, obstacles, tuple(float(v) for v in bounds), frame)  # type: ignore[arg-type]
