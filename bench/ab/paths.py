"""A/B of the planned paths: every bench pair planned on a git revision and on the working tree.

``python -m bench.ab.paths REV [--pairs N] [--maps NAME ...] [--algorithms NAME ...]`` builds
the inputs once, here: each Hamburg map of the suite (:mod:`bench.suites.hamburg`: its
footprints at 1 m, both samplings of :mod:`bench.scenarios.hamburg_pairs` with the suite's
seeds, ``N`` pairs each, 50 as in ``python -m bench.run``) and the paper case
(:mod:`bench.suites.paper`: its obstacles, 0.1 m, its vehicle, its five pairs), as plain
coordinates in a JSON file. Then :mod:`bench.ab.plan_cases` plans them with every algorithm,
once on ``REV``'s files (exported to a temporary folder, its ``planner`` imported; any layout
will do, it uses only the facade) and once on the working tree, each in its own process.

It prints per map, sampling and algorithm the pairs, how many statuses differ, how many
lengths and minimum clearances differ by more than 1 mm and the largest differences; the exit
code is 1 when anything differs beyond 1 mm. REV's process compiles its numba kernels first
(a cold cache: minutes).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import shapely
import shapely.geometry

from bench.ab.trees import WORKING_TREE, check_inside, revision_tree, run_in
from bench.common.datasets import HAMBURG_DATASETS, data_root, load_footprints
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites import paper
from planner import UAVConfig, build_map

__all__ = [
    "ALGORITHMS",
    "PAPER",
    "GroupRow",
    "compare",
    "hamburg_case",
    "main",
    "paired",
    "paper_case",
    "plan_differs",
]

ALGORITHMS = ("astar_apf", "astar_smooth", "astar", "apf")
PAPER = "paper"
TOLERANCE_M = 1e-3
_SEEDS = {"anywhere": 7, "open space": 8}  # bench.suites.hamburg.run_dataset: seed, seed + 1
_CHILD = Path(__file__).with_name("plan_cases.py")
_DEADLINE_S = 300.0  # per plan: far beyond any bench pair, so no side times out under load

Point = tuple[float, float]
Row = dict[str, Any]  # one plan of one side: bench.ab.plan_cases's row


def _changed(uav: UAVConfig) -> dict[str, Any]:
    """The vehicle's settings that are not the defaults (the names any revision knows)."""
    default = UAVConfig()
    return {
        f.name: getattr(uav, f.name)
        for f in fields(uav)
        if getattr(uav, f.name) != getattr(default, f.name)
    }


def _case(
    name: str,
    obstacles: Sequence[shapely.Geometry],
    bounds: Sequence[float],
    resolution_m: float,
    uav: UAVConfig,
    pairs: Sequence[tuple[str, tuple[Point, Point]]],
) -> dict[str, Any]:
    return {
        "name": name,
        "obstacles": [shapely.geometry.mapping(o) for o in obstacles],
        "bounds": list(bounds),
        "resolution_m": resolution_m,
        "uav": _changed(uav),
        "pairs": [{"sampling": s, "start": a, "goal": b} for s, (a, b) in pairs],
    }


def hamburg_case(root: Path, name: str, pairs: int) -> dict[str, Any]:
    """A Hamburg map with the suite's pairs of both samplings."""
    footprints = load_footprints(root, name)
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    required = UAVConfig().required_clearance_m
    chosen = [
        (sampling, pair)
        for sampling, seed in _SEEDS.items()
        for pair in sample_pairs(
            city, pairs, seed, required_m=required, open_space=sampling == "open space"
        )
    ]
    obstacles = [o.geometry for o in footprints.obstacles]
    return _case(name, obstacles, footprints.bounds, 1.0, UAVConfig(), chosen)


def paper_case(pairs: int = len(paper.PAIRS)) -> dict[str, Any]:
    """The paper's map, vehicle and first ``pairs`` pairs."""
    chosen = [("paper pairs", pair) for pair in paper.PAIRS[:pairs]]
    return _case(PAPER, paper.OBSTACLES, paper.BOUNDS, paper.RESOLUTION_M, paper.UAV, chosen)


@dataclass(frozen=True)
class GroupRow:
    """One map, sampling and algorithm: how the two sides' plans compare (metres)."""

    case: str
    sampling: str
    algorithm: str
    pairs: int
    statuses_differ: int
    lengths_differ: int
    max_length_diff_m: float
    clearances_differ: int
    max_clearance_diff_m: float

    @property
    def differs(self) -> bool:
        """Whether any plan of the group differs in status or beyond the tolerance."""
        return bool(self.statuses_differ or self.lengths_differ or self.clearances_differ)


def _difference(a: float | None, b: float | None) -> float:
    """``|a - b|``; 0 for two equal values (two infinities, two missing), else inf if undefined.

    >>> _difference(1.0, 1.5), _difference(math.inf, math.inf), _difference(None, 2.0)
    (0.5, 0.0, inf)
    """
    if a == b or (a is not None and b is not None and math.isnan(a) and math.isnan(b)):
        return 0.0
    if a is None or b is None:
        return math.inf
    gap = abs(a - b)
    return math.inf if math.isnan(gap) else gap


def paired(old: Sequence[Row], new: Sequence[Row]) -> list[tuple[Row, Row]]:
    """Each plan of the old side beside the same (map, sampling, pair, algorithm) of the new."""
    ours = {(r["case"], r["sampling"], r["pair"], r["algorithm"]): r for r in new}
    both = []
    for row in old:
        theirs = ours.pop((row["case"], row["sampling"], row["pair"], row["algorithm"]), None)
        if theirs is None:
            raise ValueError(f"a plan of the old side only: {row}")
        both.append((row, theirs))
    if ours:
        raise ValueError(f"plans of the new side only: {sorted(ours)[:3]}")
    return both


def plan_differs(old: Row, new: Row, tolerance_m: float = TOLERANCE_M) -> bool:
    """Whether two plans differ in status, or in length or min clearance beyond the tolerance."""
    return (
        old["status"] != new["status"]
        or _difference(old["length_m"], new["length_m"]) > tolerance_m
        or _difference(old["min_clearance_m"], new["min_clearance_m"]) > tolerance_m
    )


def compare(
    old: Sequence[Row], new: Sequence[Row], tolerance_m: float = TOLERANCE_M
) -> list[GroupRow]:
    """The two sides' rows (:mod:`bench.ab.plan_cases`), plan by plan, grouped."""
    groups: dict[tuple[str, str, str], list[tuple[Row, Row]]] = {}
    for o, n in paired(old, new):
        groups.setdefault((o["case"], o["sampling"], o["algorithm"]), []).append((o, n))
    rows = []
    for (case, sampling, algorithm), both in groups.items():
        lengths = [_difference(o["length_m"], n["length_m"]) for o, n in both]
        clear = [_difference(o["min_clearance_m"], n["min_clearance_m"]) for o, n in both]
        row = GroupRow(
            case,
            sampling,
            algorithm,
            len(both),
            sum(o["status"] != n["status"] for o, n in both),
            sum(d > tolerance_m for d in lengths),
            max(lengths),
            sum(d > tolerance_m for d in clear),
            max(clear),
        )
        rows.append(row)
    return rows


def _described(old: Row, new: Row) -> str:
    sides = [
        f"{r['status']}, {r['length_m']} m long, {r['min_clearance_m']} m clear" for r in (old, new)
    ]
    return (
        f"{old['case']}, {old['sampling']}, pair {old['pair']}, {old['algorithm']}: "
        f"old {sides[0]}; new {sides[1]}"
    )


def _plan_on(tree: Path, job: Path, folder: Path, side: str) -> list[Row]:
    out = folder / f"{side}.json"
    run_in(tree, [str(_CHILD), str(job), str(out)])
    done = json.loads(out.read_text())
    check_inside(tree, done["planner"])
    print(f"{side}: planner {done['planner']}", flush=True)
    return done["rows"]


def _cases(maps: Sequence[str], pairs: int) -> list[dict[str, Any]]:
    root = data_root()
    cases = []
    for name in maps:
        if name == PAPER:
            cases.append(paper_case(pairs))
            continue
        if root is None:
            raise SystemExit("benchmark data not found (../shared/benchmarks, SKYROUTE_BENCH_DATA)")
        cases.append(hamburg_case(root, name, pairs))
    return cases


def main(argv: Sequence[str] | None = None) -> int:
    """Plan both sides, print the comparison; 1 if any plan differs beyond 1 mm."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision")
    parser.add_argument("--pairs", type=int, default=50, help="pairs per sampling (paper: 5)")
    parser.add_argument(
        "--maps", nargs="+", choices=[*HAMBURG_DATASETS, PAPER], default=[*HAMBURG_DATASETS, PAPER]
    )
    parser.add_argument("--algorithms", nargs="+", choices=ALGORITHMS, default=list(ALGORITHMS))
    args = parser.parse_args(argv)
    started, load = time.monotonic(), os.getloadavg()[0]
    job = {
        "cases": _cases(args.maps, args.pairs),
        "algorithms": args.algorithms,
        "deadline_s": _DEADLINE_S,
    }
    with tempfile.TemporaryDirectory(prefix="skyroute-paths-ab-") as name:
        folder = Path(name)
        (folder / "cases.json").write_text(json.dumps(job))
        with revision_tree(args.revision) as tree:
            old = _plan_on(tree, folder / "cases.json", folder, "old")
        new = _plan_on(WORKING_TREE, folder / "cases.json", folder, "new")
    rows = compare(old, new)
    print(
        f"old: {args.revision}, new: the working tree; {len(old)} plans a side, "
        f"{time.monotonic() - started:.0f} s, load {load:.2f} at the start"
    )
    print(
        "| map | sampling | algorithm | pairs | statuses differ | lengths > 1 mm | "
        "largest length diff m | clearances > 1 mm | largest clearance diff m |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r.case} | {r.sampling} | {r.algorithm} | {r.pairs} | {r.statuses_differ} | "
            f"{r.lengths_differ} | {r.max_length_diff_m:.2e} | {r.clearances_differ} | "
            f"{r.max_clearance_diff_m:.2e} |"
        )
    differing = sum(r.differs for r in rows)
    print(f"groups that differ: {differing} of {len(rows)}")
    for o, n in paired(old, new):
        if plan_differs(o, n):
            print(_described(o, n))
    return 1 if differing else 0


if __name__ == "__main__":
    raise SystemExit(main())
