"""Plans the cases of a JSON file with whichever ``planner`` is importable: one side of an A/B.

``python -P bench/ab/plan_cases.py CASES.json OUT.json``, run by :mod:`bench.ab.paths` with the
working directory and ``PYTHONPATH`` at the tree under test. It imports nothing of the project
but the facade's long-standing names (``build_map``, ``plan``, ``warm_up``, ``UAVConfig``,
``Deadline``, ``PlanningError``), so it runs on revisions of any layout. Each case is obstacles
(GeoJSON geometries in metres), bounds, a resolution, the vehicle's settings and named pairs;
each algorithm plans every pair. ``OUT.json`` holds the planner's ``__file__`` (which tree was
measured) and one row per plan: status (or error code), length and minimum clearance.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import shapely.geometry

import planner

__all__ = ["main", "plan_case"]


def plan_case(case: dict[str, Any], algorithms: list[str], deadline_s: float) -> list[dict]:
    """One row per pair and algorithm of ``case``; a planning error is its row's status."""
    obstacles = [shapely.geometry.shape(geometry) for geometry in case["obstacles"]]
    city = planner.build_map(obstacles, bounds=case["bounds"], resolution=case["resolution_m"])
    uav = planner.UAVConfig(**case["uav"])
    rows = []
    for index, pair in enumerate(case["pairs"]):
        for algorithm in algorithms:
            row = {
                "case": case["name"],
                "sampling": pair["sampling"],
                "pair": index,
                "algorithm": algorithm,
            }
            try:
                result = planner.plan(
                    city,
                    pair["start"],
                    pair["goal"],
                    algorithm=algorithm,
                    uav=uav,
                    deadline=planner.Deadline.after(deadline_s),
                )
            except planner.PlanningError as error:
                rows.append(
                    {**row, "status": error.code, "length_m": None, "min_clearance_m": None}
                )
                continue
            metrics = result.metrics
            rows.append(
                {
                    **row,
                    "status": result.status.value,
                    "length_m": metrics.length_m,
                    "min_clearance_m": metrics.min_clearance_m,
                }
            )
    return rows


def main(argv: list[str]) -> None:
    """Read the cases, plan them, write the rows and the planner's file."""
    source, target = argv
    job = json.loads(Path(source).read_text())
    # Compile (or load) the kernels first: inside the first plan, compiling on a cold cache
    # counts against that plan's deadline (under load, minutes: in one run the very first
    # plan of the exported tree came back with another status than the working tree's).
    planner.warm_up()
    rows = []
    for case in job["cases"]:
        rows += plan_case(case, job["algorithms"], job["deadline_s"])
    Path(target).write_text(json.dumps({"planner": planner.__file__, "rows": rows}))


if __name__ == "__main__":
    main(sys.argv[1:])
