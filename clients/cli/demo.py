"""``skyroute demo``: plan across the built-in city district and print each planner's figures."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from planner import DEMO_BOUNDS, DEMO_GOAL, DEMO_START, build_map, demo_city, plan

__all__ = ["main"]

_COLUMNS = ("length_m", "min_clearance_m", "mean_clearance_m", "waypoint_count", "planning_ms")


def _cell(value: float) -> str:
    """A right-aligned table cell: counts as integers, measures with two decimals."""
    return f"{value:>16d}" if isinstance(value, int) else f"{value:>16.2f}"


def main(argv: Sequence[str] | None = None) -> int:
    """Plan from the demo start to the demo goal with each algorithm and print a table."""
    parser = argparse.ArgumentParser(prog="skyroute demo", description=__doc__)
    parser.add_argument("--resolution", type=float, default=1.0, help="grid cell size in metres")
    args = parser.parse_args(argv)
    city = build_map(demo_city(), bounds=DEMO_BOUNDS, resolution=args.resolution)
    print(
        f"demo district {DEMO_BOUNDS}, {city.grid.rows}x{city.grid.cols} cells, "
        f"built in {city.build_ms:.0f} ms; start {DEMO_START} -> goal {DEMO_GOAL}"
    )
    print(f"{'algorithm':<10} {'status':<14} " + " ".join(f"{c:>16}" for c in _COLUMNS))
    for algorithm in ("astar", "apf", "astar_apf"):
        result = plan(city, DEMO_START, DEMO_GOAL, algorithm=algorithm)
        figures = " ".join(_cell(getattr(result.metrics, c)) for c in _COLUMNS)
        print(f"{algorithm:<10} {result.status.value:<14} {figures}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
