"""A published zone file over Hamburg: a zone from 60 m flown under or round, one of hours met.

::

    python -m bench.suites.zone_file              # both tables (a minute or two)
    python -m bench.suites.zone_file --pairs 40   # fewer candidate pairs

Hand-run, not part of ``python -m bench.run`` (issue 19's target: "a published zone file over
the map with a floor of 60 m: a flight cruising at 40 m passes under it; one at 80 m goes around
or descends; a zone active from t = 30 s to t = 90 s is avoided only then"). The zones are an
ED-318 document made here over ``hamburg_1km2`` (buildings from ``building:levels``, 3 m a
level, else 12 m) and read by the service's reader (:mod:`service.maps.zone_files`): a
PROHIBITED strip 120 m wide north-south over the middle 60 % of the map from 60 m to 120 m AGL,
and a PROHIBITED strip 120 m wide east-west over the middle 60 % from the ground to 120 m active
from 30 s to 90 s after the departure. Seeded pairs whose straight line crosses a strip (both
ends outside it) are planned (``astar_apf``) with and without the file. The first table: at 40 m
(band 40-40), at 80 m (80-80) and preferring 80 m in a band of 20-80 m, how many plans cross the
strip's footprint, the medians of length and flight time over the plan without the file, and the
stretches that come closer to the strip than the required clearance where it reaches their
height (checked exactly with shapely). The second: flat plans departing at once; how many would
meet the timed strip while it holds if they ignored it (planned on the same map departing long
before its hours); of those, how many go round it and how many cross it at other times (and
how many of these wait at its edge for it to close: ``metrics.zone_wait_s``), and the median of
their arrival over the arrival ignoring the strip; the pairs planned ignoring it that are not
planned with it (a start in the strip that must be left before it opens); of the others, how
many cross it (outside its hours) and how many are the plan without it; and how many plans meet
it while it holds (checked exactly in time, :func:`planner.problem.zone_times.zones_met`).
Prints Markdown.
"""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from bench.common.datasets import HAMBURG_DATASETS, load_footprints, required_data_root
from bench.common.markdown import num, table
from bench.common.timing import median, median_ratio
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import (
    AltitudeConfig,
    HeightRule,
    LocalFrame,
    PlanningError,
    UAVConfig,
    ZoneClearance,
    ZoneTerms,
    build_map,
    obstacles_from_geojson,
    plan,
)
from planner.problem.zone_times import zones_met
from service.maps.zone_files import read_zone_files
from service.schemas import ZoneFileIn

__all__ = ["HALF_LENGTH", "HALF_WIDTH_M", "UAV", "main", "ring_of"]

EPOCH = 1_800_000_000.0  # the departure, UNIX seconds
HALF_WIDTH_M = 60.0
HALF_LENGTH = 0.3  # each strip spans 60 % of the map: there is a way round either end
UAV = UAVConfig()


def _instant(seconds_after: float) -> str:
    return datetime.fromtimestamp(EPOCH + seconds_after, UTC).isoformat().replace("+00:00", "Z")


def _zone(identifier: str, ring: list[list[float]], layer: dict, periods: list | None) -> dict:
    properties: dict[str, Any] = {
        "identifier": identifier,
        "country": "DEU",
        "type": "PROHIBITED",
        "variant": "COMMON",
        "zoneAuthority": [{"purpose": "AUTHORIZATION"}],
    }
    if periods:
        properties["limitedApplicability"] = periods
    geometry = {"type": "Polygon", "coordinates": [ring], "layer": layer}
    return {"type": "Feature", "properties": properties, "geometry": geometry}


def ring_of(frame: LocalFrame, box: shapely.Polygon) -> list[list[float]]:
    xy = np.asarray(box.exterior.coords)
    lon, lat = frame.to_lonlat(xy[:, 0], xy[:, 1])
    return [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]


def zone_file(frame: LocalFrame, bounds: tuple[float, ...]) -> tuple[dict, shapely.Geometry, ...]:
    """The ED-318 document, and the two strips' footprints (the floor's, the timed one's)."""
    min_x, min_y, max_x, max_y = bounds
    cx, cy = 0.5 * (min_x + max_x), 0.5 * (min_y + max_y)
    half_x, half_y = HALF_LENGTH * (max_x - min_x), HALF_LENGTH * (max_y - min_y)
    floor = shapely.box(cx - HALF_WIDTH_M, cy - half_y, cx + HALF_WIDTH_M, cy + half_y)
    timed = shapely.box(cx - half_x, cy - HALF_WIDTH_M, cx + half_x, cy + HALF_WIDTH_M)
    high = {"lower": 60, "lowerReference": "AGL", "upper": 120, "upperReference": "AGL", "uom": "m"}
    low = {**high, "lower": 0}
    hours = [{"startDateTime": _instant(30.0), "endDateTime": _instant(90.0)}]
    features = [
        _zone("HH-FLOOR60", ring_of(frame, floor), high, None),
        _zone("HH-HOURS", ring_of(frame, timed), low, hours),
    ]
    metadata = {"provider": [{"lang": "en-GB", "text": "skyroute bench"}]}
    return {"type": "FeatureCollection", "metadata": metadata, "features": features}, floor, timed


def _setting(root: Path) -> dict[str, Any]:
    footprints = load_footprints(root, "hamburg_1km2")
    collection = json.loads((root / HAMBURG_DATASETS["hamburg_1km2"]).read_text())
    keep = lambda f: bool((f.get("properties") or {}).get("building"))  # noqa: E731
    rule = HeightRule(level_height_m=3.0, default_height_m=12.0)
    buildings, _ = obstacles_from_geojson(collection, footprints.frame, keep, rule)
    document, floor, timed = zone_file(footprints.frame, footprints.bounds)
    read = read_zone_files([ZoneFileIn(format="ed318", document=document)], footprints.frame, None)
    assert not read.ignored, read.ignored
    zoned = build_map([*buildings, *read.obstacles], bounds=footprints.bounds)
    plain = build_map(buildings, bounds=footprints.bounds)
    return {"zoned": zoned, "plain": plain, "floor": floor, "timed": timed}


def _crossing(pairs, footprint: shapely.Geometry) -> list:
    """The pairs whose straight line crosses ``footprint``, both ends well outside it."""
    outside = footprint.buffer(2 * UAV.required_clearance_m)
    return [
        p
        for p in pairs
        if shapely.LineString(p).intersects(footprint)
        and not any(outside.contains(shapely.Point(end)) for end in p)
    ]


def floor_rows(setting: dict[str, Any], pairs: list) -> list[list[str]]:
    """The first table: the zone from 60 m, at three vertical envelopes."""
    rows = []
    floor, reach_m = setting["floor"], 60.0 - AltitudeConfig().vertical_clearance_m
    for label, band in (
        ("40 m", (40, 40, 40)),
        ("80 m", (80, 80, 80)),
        ("80 m in 20-80", (20, 80, 80)),
    ):
        uav = UAVConfig(altitude=AltitudeConfig(min_m=band[0], max_m=band[1], cruise_m=band[2]))
        runs = []
        for start, goal in _crossing(pairs, floor):
            try:
                zoned = plan(setting["zoned"], start, goal, uav=uav, zones=ZoneTerms(EPOCH))
                plain = plan(setting["plain"], start, goal, uav=uav)
            except PlanningError:
                continue
            if zoned.reached and plain.reached:
                runs.append((zoned, plain))
        line = [shapely.LineString(z.waypoints) for z, _ in runs]
        close = sum(
            z.level.cruise_m > reach_m and path.distance(floor) < UAV.required_clearance_m - 1e-6
            for (z, _), path in zip(runs, line, strict=True)
        )
        lengths = [z.metrics.length_m for z, _ in runs], [p.metrics.length_m for _, p in runs]
        times = (
            [z.metrics.flight_time_s for z, _ in runs],
            [p.metrics.flight_time_s for _, p in runs],
        )
        rows.append(
            [
                label,
                str(len(runs)),
                str(sum(path.intersects(floor) for path in line)),
                num(median_ratio(*lengths), 3),
                num(median_ratio(*times), 3),
                num(median([z.level.cruise_m for z, _ in runs]), 0),
                str(close),
            ]
        )
    return rows


def hours_row(setting: dict[str, Any], pairs: list) -> list[str]:
    """The second table: the strip from 30 s to 90 s, flat plans departing at EPOCH."""
    timed, terms = setting["timed"], ZoneTerms(EPOCH)
    world = setting["zoned"].world
    index = next(i for i, o in enumerate(world.obstacles) if o.id == "HH-HOURS")
    candidate = np.array([index])
    clearance = ZoneClearance(UAV.required_clearance_m, 0.0)
    keys = ("pairs", "not planned", "would meet", "round", "crossed", "waited")
    counts = dict.fromkeys((*keys, "others crossing", "as without", "met"), 0)
    later: list[float] = []  # arrival with the zone over arrival ignoring it, of those meeting it
    for start, goal in _crossing(pairs, timed):
        try:
            ignoring = plan(setting["zoned"], start, goal, zones=ZoneTerms(EPOCH - 1e4))
        except PlanningError:
            continue
        counts["pairs"] += 1
        try:
            zoned = plan(setting["zoned"], start, goal, zones=terms)
        except PlanningError:
            counts["not planned"] += 1
            continue
        if zones_met(world, ignoring, candidate, terms, clearance):
            counts["would meet"] += 1
            crossed = shapely.LineString(zoned.waypoints).intersects(timed)
            counts["crossed" if crossed else "round"] += 1
            counts["waited"] += (zoned.metrics.zone_wait_s or 0.0) > 0.0
            later.append(zoned.metrics.arrival_s / ignoring.metrics.arrival_s)
        else:
            counts["others crossing"] += shapely.LineString(zoned.waypoints).intersects(timed)
            counts["as without"] += np.array_equal(zoned.waypoints, ignoring.waypoints)
        counts["met"] += bool(zones_met(world, zoned, candidate, terms, clearance))
    arrival = f"{float(np.median(later)):.3f}" if later else "n/a"
    return [str(value) for value in counts.values()] + [arrival]


def main(argv: list[str] | None = None) -> None:
    """Print both tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=80, help="candidate pairs sampled")
    args = parser.parse_args(argv)
    root = required_data_root()
    setting = _setting(root)
    pairs = sample_pairs(
        setting["plain"], args.pairs, 19, required_m=UAV.required_clearance_m, open_space=False
    )
    headers = [
        "zone 60-120 m, cruise",
        "pairs",
        "cross its footprint",
        "length zone/none",
        "time zone/none",
        "level m",
        "stretches too close",
    ]
    print("\n".join(table(headers, floor_rows(setting, pairs))))
    headers = [
        "pairs, zone 30-90 s",
        "not planned",
        "would meet it",
        "of those: round",
        "of those: cross it",
        "of those: wait for it",
        "others: cross it",
        "others: as without it",
        "meet it while it holds",
        "arrival zone/none (would meet)",
    ]
    print("\n".join(table(headers, [hours_row(setting, pairs)])))


if __name__ == "__main__":
    main()
