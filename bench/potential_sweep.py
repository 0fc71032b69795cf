"""The A* potential weight against issue 8's quality rows: what clearance the gap costs, per map.

``python -m bench.potential_sweep 40 20 10`` runs the Hamburg suite's pairs (50 per sampling,
the gap on the first 12, no cross-check) on every footprint set once per weight, and prints
for each map and sampling astar_apf's minimum-clearance and length ratios against
astar_smooth (medians of per-pair ratios) and its median gap to the shortest path at the same
clearance. Quality only: the times of these runs are not reported.
"""

from __future__ import annotations

import argparse

from bench.datasets import HAMBURG_DATASETS, data_root
from bench.hamburg_suite import run_dataset
from planner import PlannerConfig

__all__ = ["sweep_lines"]


def sweep_lines(weight: float, dataset: str) -> list[str]:
    """One line per sampling of ``dataset`` with astar_apf at this potential weight."""
    root = data_root()
    if root is None:
        raise SystemExit("benchmark data not found: ../shared/benchmarks or SKYROUTE_BENCH_DATA")
    config = PlannerConfig(potential_weight=weight)
    results = run_dataset(root, dataset=dataset, pairs=50, builds=1, crosscheck_paths=0,
                          gap_workers=1, config=config)  # fmt: skip
    rows = {row.sampling: row for row in results.rows if row.algorithm == "astar_apf"}
    lines = []
    for ratio in results.ratio_rows:
        if (ratio.algorithm, ratio.baseline) != ("astar_apf", "astar_smooth"):
            continue
        row = rows[ratio.sampling]
        lines.append(
            f"weight {weight:g} | {dataset} | {ratio.sampling} | min clearance "
            f"{ratio.min_clearance_ratio:.2f} | length {ratio.length_ratio:.3f} | gap "
            f"{100 * row.gap_median:.2f} % | below required {row.violations} | "
            f"reached {row.reached}/{row.pairs}"
        )
    return lines


def main(argv: list[str] | None = None) -> None:
    """Print the sweep's lines as they come."""
    parser = argparse.ArgumentParser(prog="python -m bench.potential_sweep")
    parser.add_argument("weights", nargs="+", type=float, help="potential weights (default 40)")
    for weight in parser.parse_args(argv).weights:
        for dataset in HAMBURG_DATASETS:
            for line in sweep_lines(weight, dataset):
                print(line, flush=True)


if __name__ == "__main__":
    main()
