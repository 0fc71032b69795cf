"""A dispatcher's missions across a mirrored city: from a few depots to customers 1-6 km away.

Eight depots sit on a ring of 0.3 times the city's side round its centre, each at the free
point of its copy of the district nearest its place on the ring; every mission takes off from
a pad of a depot (a free point within ``PAD_RADIUS_M`` of it, no two pads closer than
``ENDPOINT_SPACING_M``: a plan holds at its goal, and two UAVs cannot share a spot) and flies
to a customer: a free point of the district in any copy, 1 to 6 km from the depot in a
straight line. The depots take the missions in turn; departures are drawn within the same
60 s window as the 50-mission fleet on Hamburg (:mod:`bench.suites.fleet`). Seeded.
"""

from __future__ import annotations

import math

import numpy as np

from bench.scenarios.mirrored_city import MirroredCity, placed_point
from bench.suites.fleet import DEPARTURE_WINDOW_S, DEPOTS, ENDPOINT_SPACING_M
from planner import Mission, UAVConfig

__all__ = ["CUSTOMER_M", "PAD_RADIUS_M", "depot_missions"]

CUSTOMER_M = (1000.0, 6000.0)
PAD_RADIUS_M = 50.0  # a city depot's pads: 25 spaced ones each (the Hamburg fleet's 25 m holds 13)
RING = 0.3  # of the city's side, round its centre

Point = tuple[float, float]


def depot_missions(
    city: MirroredCity, free: np.ndarray, count: int, seed: int, uav: UAVConfig
) -> list[Mission]:
    """``count`` seeded missions from the depots to customers; ``free`` are district points.

    ``free`` (N x 2) should lie in the district's largest free region, whose streets reach
    its margin, so that every copy's region joins its neighbours'.
    """
    rng = np.random.default_rng(seed)
    pads = [_pads(city, free, depot) for depot in _depot_places(city)]
    taken: list[list[Point]] = [[] for _ in pads]
    departures = np.sort(rng.uniform(0.0, DEPARTURE_WINDOW_S, count))
    missions = []
    for k in range(count):
        depot = k % len(pads)
        start = _spaced(pads[depot], taken[depot], rng)
        goal = _customer(city, free, start, rng)
        missions.append(Mission(f"d{depot}-{k:03d}", start, goal, float(departures[k]), 0, uav))
    return missions


def _depot_places(city: MirroredCity) -> list[Point]:
    min_x, min_y, max_x, max_y = city.bounds
    side = min(max_x - min_x, max_y - min_y)
    centre = ((min_x + max_x) / 2, (min_y + max_y) / 2)
    angles = np.arange(DEPOTS) * 2 * math.pi / DEPOTS
    return [
        (centre[0] + RING * side * math.cos(a), centre[1] + RING * side * math.sin(a))
        for a in angles
    ]


def _copy_of(city: MirroredCity, point: Point) -> tuple[int, int]:
    min_x, min_y, max_x, max_y = city.district_bounds
    i = int((point[0] - city.bounds[0]) // (max_x - min_x))
    j = int((point[1] - city.bounds[1]) // (max_y - min_y))
    return min(i, city.copies - 1), min(j, city.copies - 1)


def _pads(city: MirroredCity, free: np.ndarray, place: Point) -> list[Point]:
    """The free points within ``PAD_RADIUS_M`` of the depot nearest ``place``, in the city."""
    i, j = _copy_of(city, place)
    offset = np.array(placed_point(city, (0.0, 0.0), i, j)) - placed_point(city, (0.0, 0.0), 0, 0)
    # a copy is the district mirrored then moved: mirroring back is placing again, less the move
    back = np.array(placed_point(city, tuple(np.asarray(place) - offset), i, j)) - offset
    depot = free[np.argmin(np.hypot(*(free - back).T))]
    near = np.unique(free[np.hypot(*(free - depot).T) <= PAD_RADIUS_M], axis=0)
    return [placed_point(city, (float(x), float(y)), i, j) for x, y in near]


def _spaced(pads: list[Point], taken: list[Point], rng: np.random.Generator) -> Point:
    for index in rng.permutation(len(pads)):  # bounded by the depot's pads
        pad = pads[int(index)]
        if all(math.dist(pad, other) >= ENDPOINT_SPACING_M for other in taken):
            taken.append(pad)
            return pad
    raise RuntimeError("a depot ran out of spaced pads: fewer missions, or more depots")


def _customer(
    city: MirroredCity, free: np.ndarray, depot: Point, rng: np.random.Generator
) -> Point:
    """A free point of a random copy, ``CUSTOMER_M`` from the depot in a straight line."""
    for _ in range(100_000):  # bounded: almost every draw of a copy near enough succeeds
        x, y = free[int(rng.integers(len(free)))]
        i, j = (int(v) for v in rng.integers(city.copies, size=2))
        goal = placed_point(city, (float(x), float(y)), i, j)
        if CUSTOMER_M[0] <= math.dist(depot, goal) <= CUSTOMER_M[1]:
            return goal
    raise RuntimeError("no customer within reach of the depot")
