"""A published CONDITIONAL zone over Hamburg: flown through or round it, by its weight.

``python -m bench.suites.soft_zone_file --pairs 80`` on ``hamburg_1km2`` (the footprints as
walls: flat plans, ``astar_apf`` defaults or ``--algorithm``): an ED-318 document made here with
one CONDITIONAL strip from the ground to 120 m, north-south across the middle (120 m wide, 60 %
of the map long: a way round either end), read by the service's reader with the soft zones'
weight ``w`` (``SKYROUTE_ZONE_CONDITIONAL_WEIGHT``) for each ``w`` in turn. Seeded pairs whose
straight line crosses the strip. Per weight: the pairs planned; how many plans cross the strip;
the median length flown inside it (``metrics.soft_zone_length_m``); the medians of the per-pair
ratios to the plan without the zone of the length and of the weighted length (length plus ``w``
times the length inside); and how many plans cost more, weighted, than the plan without the zone
would cost flown in it (exactly, by shapely): the search weighs the zone on its grid and beside
the potential field, so this counts where that reading misleads it. Prints Markdown.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import shapely

from bench.common.datasets import load_footprints, required_data_root
from bench.common.markdown import num, table
from bench.common.timing import median, median_ratio
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.zone_file import HALF_LENGTH, HALF_WIDTH_M, UAV, ring_of
from planner import PlanningError, build_map, plan
from service.maps.zone_files import read_zone_files
from service.maps.zone_parts import ZoneWeights
from service.schemas import ZoneFileIn

__all__ = ["main"]

WEIGHTS = (0.0, 1.0, 4.0, 16.0)
_GROUND_TO_120 = {"lower": 0, "lowerReference": "AGL", "upper": 120, "upperReference": "AGL"}


def _document(ring: list[list[float]]) -> dict:
    """An ED-318 document holding the one CONDITIONAL strip."""
    properties = {
        "identifier": "HH-COND",
        "country": "DEU",
        "type": "CONDITIONAL",
        "variant": "COMMON",
        "zoneAuthority": [{"purpose": "AUTHORIZATION"}],
    }
    layer = {**_GROUND_TO_120, "uom": "m"}
    geometry = {"type": "Polygon", "coordinates": [ring], "layer": layer}
    feature = {"type": "Feature", "properties": properties, "geometry": geometry}
    metadata = {"provider": [{"lang": "en-GB", "text": "skyroute bench"}]}
    return {"type": "FeatureCollection", "metadata": metadata, "features": [feature]}


def _strip(bounds: tuple[float, ...]) -> shapely.Geometry:
    min_x, min_y, max_x, max_y = bounds
    cx, cy = 0.5 * (min_x + max_x), 0.5 * (min_y + max_y)
    half_y = HALF_LENGTH * (max_y - min_y)
    return shapely.box(cx - HALF_WIDTH_M, cy - half_y, cx + HALF_WIDTH_M, cy + half_y)


def _row(weight: float, runs: list, strip: shapely.Geometry) -> list[str]:
    """One weight's row from its (zoned, plain) plan pairs."""
    inside = [z.metrics.soft_zone_length_m for z, _ in runs]
    plain_cost = [
        p.metrics.length_m + weight * shapely.LineString(p.waypoints).intersection(strip).length
        for _, p in runs
    ]
    weighted = [z.metrics.weighted_length_m for z, _ in runs]
    crossing = sum(shapely.LineString(z.waypoints).intersects(strip) for z, _ in runs)
    dearer = sum(w > c + 1e-6 for w, c in zip(weighted, plain_cost, strict=True))
    lengths = [z.metrics.length_m for z, _ in runs], [p.metrics.length_m for _, p in runs]
    return [
        num(weight, 0),
        str(len(runs)),
        str(crossing),
        num(median(inside), 1),
        num(median_ratio(*lengths), 3),
        num(median_ratio(weighted, [p.metrics.length_m for _, p in runs]), 3),
        str(dearer),
    ]


def rows(root: Path, pairs: int, algorithm: str = "astar_apf") -> list[list[str]]:
    """The table's rows, one per weight, each pair planned by ``algorithm``."""
    footprints = load_footprints(root, "hamburg_1km2")
    strip = _strip(footprints.bounds)
    plain = build_map(footprints.obstacles, bounds=footprints.bounds)
    sampled = sample_pairs(plain, pairs, 23, required_m=UAV.required_clearance_m, open_space=False)
    crossing = [p for p in sampled if shapely.LineString(p).intersects(strip)]
    document = ZoneFileIn(format="ed318", document=_document(ring_of(footprints.frame, strip)))
    out = []
    for weight in WEIGHTS:
        read = read_zone_files([document], footprints.frame, None, ZoneWeights(conditional=weight))
        zoned = build_map([*footprints.obstacles, *read.obstacles], bounds=footprints.bounds)
        runs = []
        for start, goal in crossing:
            try:
                runs.append(
                    (
                        plan(zoned, start, goal, algorithm=algorithm),
                        plan(plain, start, goal, algorithm=algorithm),
                    )
                )
            except PlanningError:
                continue
        out.append(_row(weight, [(z, p) for z, p in runs if z.reached and p.reached], strip))
    return out


def main(argv: list[str] | None = None) -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=80, help="candidate pairs sampled")
    parser.add_argument("--algorithm", default="astar_apf", help="the planner of every pair")
    args = parser.parse_args(argv)
    root = required_data_root()
    headers = [
        "weight",
        "pairs",
        "cross the strip",
        "m inside (median)",
        "length zone/none",
        "weighted length zone/none",
        "dearer than the plain path",
    ]
    print("\n".join(table(headers, rows(root, args.pairs, args.algorithm))))


if __name__ == "__main__":
    main()
