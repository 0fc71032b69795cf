"""``skyroute demo``: plan across the built-in city district and print each planner's figures."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from planner import DEMO_BOUNDS, DEMO_GOAL, DEMO_START, build_map, demo_city, plan

__all__ = ["main"]

_COLUMNS = ("length_m", "min_clearance_m", "mean_clearance_m", "waypoint_count", "planning_ms")


def _cell(value: float | None) -> str:
    """A right-aligned table cell: counts as integers, measures with two decimals, or a dash."""
    if value is None:
        return f"{'-':>16}"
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
    notes = []
    for algorithm in ("astar", "apf", "astar_apf"):
        result = plan(city, DEMO_START, DEMO_GOAL, algorithm=algorithm)
        # a run that stops short has no length of a flight to the goal: a dash, and a note
        shown = {c: getattr(result.metrics, c) for c in _COLUMNS}
        if not result.reached:
            shown["length_m"] = None
            notes.append(
                f"{algorithm} stopped short of the goal ({result.status.value}) "
                f"after {result.metrics.length_m:.2f} m"
            )
        figures = " ".join(_cell(value) for value in shown.values())
        print(f"{algorithm:<10} {result.status.value:<14} {figures}")
    for note in notes:
        print(note)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
