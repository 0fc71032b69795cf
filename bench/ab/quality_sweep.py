"""Two of astar_apf's settings against issue 8's quality rows: what clearance the gap costs.

``python -m bench.ab.quality_sweep --weights 40 20 --caps 6 3`` runs the Hamburg suite's pairs
(50 per sampling, the gap on all of them, no cross-check) on every footprint set (or the
``--maps`` given) once per A* potential weight and shortcut cap (what a shortcut keeps at
most of its stretch's clearance; 6 m is the danger distance, the default), and prints for
each map and sampling astar_apf's minimum-clearance, mean-clearance and length ratios against
astar_smooth (medians of per-pair ratios, both planners with the same settings), its share
of length inside the danger distance and its median gap to the shortest path at the same
minimum clearance.
Quality only: the times of these runs are not reported.
"""

from __future__ import annotations

import argparse
import itertools

from bench.common.datasets import HAMBURG_DATASETS, needed_data_root
from bench.suites.hamburg import DatasetRun, run_dataset
from planner import PlannerConfig

__all__ = ["sweep_lines"]


def sweep_lines(config: PlannerConfig, dataset: str) -> list[str]:
    """One line per sampling of ``dataset`` with astar_apf (and its baseline) under ``config``."""
    root = needed_data_root()
    options = DatasetRun(dataset=dataset, pairs=50, builds=1, crosscheck_paths=0, config=config)
    results = run_dataset(root, options)
    rows = {row.sampling: row for row in results.rows if row.algorithm == "astar_apf"}
    lines = []
    for ratio in results.ratio_rows:
        if (ratio.algorithm, ratio.baseline) != ("astar_apf", "astar_smooth"):
            continue
        row = rows[ratio.sampling]
        lines.append(
            f"weight {config.potential_weight:g} | cap {config.shortcut_keeps_at_most_m:g} m | "
            f"{dataset} | {ratio.sampling} | min clearance {ratio.min_clearance_ratio:.2f} | "
            f"mean clearance {ratio.mean_clearance_ratio:.2f} | length {ratio.length_ratio:.3f} "
            f"| inside danger {row.median_danger_share:.2f} | gap {100 * row.gap_median:.2f} % "
            f"| below required {row.violations} | reached {row.reached}/{row.pairs}"
        )
    return lines


def main(argv: list[str] | None = None) -> None:
    """Print the sweep's lines as they come."""
    parser = argparse.ArgumentParser(prog="python -m bench.ab.quality_sweep")
    parser.add_argument(
        "--weights", nargs="+", type=float, default=[40.0], help="A* potential weights (default 40)"
    )
    parser.add_argument(
        "--caps",
        nargs="+",
        type=float,
        default=[6.0],
        help="shortcut caps, m (default 6, the danger distance)",
    )
    maps = list(HAMBURG_DATASETS)
    parser.add_argument(
        "--maps", nargs="+", choices=maps, default=maps, help="footprint sets (default all)"
    )
    args = parser.parse_args(argv)
    for weight, cap in itertools.product(args.weights, args.caps):
        config = PlannerConfig(potential_weight=weight, shortcut_cap_m=cap)
        for dataset in args.maps:
            for line in sweep_lines(config, dataset):
                print(line, flush=True)


if __name__ == "__main__":
    main()
