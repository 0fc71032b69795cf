"""The flights of the UTM intents bench: random Hamburg flights, drawn clear of each other.

A flight is two to four waypoints inside the Hamburg 1 km2 map (local metres, sent as lon/lat
on the GeoJSON map), flown at :data:`SPEED_MPS` at :data:`HEIGHT_M`, departing at a given UNIX
time (:class:`FlightMaker`, which writes it as an intent body). :class:`ClearSky` keeps the
volumes of the flights drawn so far, made here as the service makes them
(:func:`volumes_of_flight`: :func:`service.utm.volumes_of_path` with the default settings), and
draws only flights that meet none of them: each is accepted, and sending it again is refused.
:mod:`bench.suites.utm_load` sends them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.common.datasets import HAMBURG_DATASETS, data_root, load_footprints
from planner import LocalFrame
from service.utm import FlownPath, Volume, VolumeSettings, first_conflict, volumes_of_path

__all__ = [
    "HEIGHT_M",
    "SPEED_MPS",
    "ClearSky",
    "FlightMaker",
    "hamburg_airspace",
    "volumes_of_flight",
]

SPEED_MPS = 10.0
HEIGHT_M = 30.0
RADIUS_M, SAFETY_M = 0.5, 0.6
HOLD_S = 30.0  # the service's default intent_margin_s: a flight holds at its end this long
_INSET_M = 20.0  # waypoints keep this far inside the map's bounds


@dataclass(frozen=True)
class FlightMaker:
    """Random flights over a map's bounds (local metres), written as intent bodies in lon/lat."""

    bounds: tuple[float, float, float, float]
    frame: LocalFrame

    def local_flight(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Two to four points inside the bounds and their times after departure at SPEED_MPS."""
        min_x, min_y, max_x, max_y = self.bounds
        count = int(rng.integers(2, 5))
        xs = rng.uniform(min_x + _INSET_M, max_x - _INSET_M, count)
        ys = rng.uniform(min_y + _INSET_M, max_y - _INSET_M, count)
        points = np.column_stack([xs, ys])
        legs = np.hypot(*np.diff(points, axis=0).T)
        return points, np.concatenate([[0.0], np.cumsum(legs) / SPEED_MPS])

    def body(self, points: np.ndarray, times_s: np.ndarray, departure_at: float) -> dict[str, Any]:
        """The intent body of a local flight: its waypoints in lon/lat, its departure."""
        lon, lat = self.frame.to_lonlat(points[:, 0], points[:, 1])
        waypoints = [
            {"x": float(x), "y": float(y), "z": HEIGHT_M, "t": float(t)}
            for x, y, t in zip(lon, lat, times_s, strict=True)
        ]
        uav = {"radius_m": RADIUS_M, "safety_distance_m": SAFETY_M}
        return {"waypoints": waypoints, "departure_at": float(departure_at), "uav": uav}


def volumes_of_flight(points: np.ndarray, times_s: np.ndarray, departure_at: float):
    """The flight's volumes, as the service makes them with its default settings."""
    heights = np.full(len(times_s), HEIGHT_M)
    end_s = departure_at + float(times_s[-1]) + HOLD_S
    path = FlownPath(points, heights, departure_at + times_s, RADIUS_M + SAFETY_M, end_s)
    return volumes_of_path(path, VolumeSettings())


class ClearSky:
    """The volumes of the flights drawn so far; new flights are drawn clear of all of them."""

    def __init__(self, maker: FlightMaker) -> None:
        self.maker = maker
        self._taken: list[tuple[float, float, tuple[Volume, ...]]] = []

    def take(self, volumes: tuple[Volume, ...]) -> None:
        """Count these volumes as taken (a flight posted some other way)."""
        starts, ends = [v.start_s for v in volumes], [v.end_s for v in volumes]
        self._taken.append((min(starts), max(ends), volumes))

    def _clear(self, volumes: tuple[Volume, ...]) -> bool:
        start, end = min(v.start_s for v in volumes), max(v.end_s for v in volumes)
        return all(
            first_conflict(volumes, theirs) is None
            for first, last, theirs in self._taken
            if first <= end and start <= last
        )

    def draw(
        self, rng: np.random.Generator, earliest_s: float, window_s: float, tries: int = 200
    ) -> dict[str, Any]:
        """The body of a random flight departing in the window that meets no flight drawn."""
        for _ in range(tries):
            points, times_s = self.maker.local_flight(rng)
            departure = earliest_s + float(rng.uniform(0.0, window_s))
            volumes = volumes_of_flight(points, times_s, departure)
            if self._clear(volumes):
                self.take(volumes)
                return self.maker.body(points, times_s, departure)
        raise RuntimeError(f"no clear flight in {tries} tries: widen the window")


def hamburg_airspace(dataset: str) -> tuple[ClearSky, dict[str, Any]]:
    """The flights' sky over a Hamburg footprint set, and the set's raw GeoJSON to register."""
    root = data_root()
    if root is None:
        raise SystemExit("no benchmark data (set SKYROUTE_BENCH_DATA)")
    footprints = load_footprints(root, dataset)
    sky = ClearSky(FlightMaker(footprints.bounds, footprints.frame))
    return sky, json.loads((root / HAMBURG_DATASETS[dataset]).read_text())
