"""Issue 23's margin figures: astar_apf variants against astar and astar_smooth, side by side.

``python -m bench.ab.margin [--maps ...] [--pairs N] [--seed S] [--gap-pairs N] [--variants ...]``
plans seeded pairs (the Hamburg suite's samplings: anywhere and in the open) on every footprint
set with plain ``astar``, ``astar_smooth`` and each ``astar_apf`` variant one after the other on
each pair, and prints per map and sampling: the median of per-pair minimum-clearance ratios
against ``astar`` and ``astar_smooth``, the length ratio against ``astar_smooth``, the share of
length within the danger distance pooled over all paths, the paths below the required
clearance, the whole call's time against the first variant's (median of per-pair ratios), and
the median gap to the shortest path at the same minimum clearance and at the same clearance
profile (:mod:`bench.suites.hamburg_gaps`) on the first ``--gap-pairs`` pairs, for the
``--gap-variants`` only (the costly measure). The suite's seeds are 7 and 8; ``--seed 101``
draws a sample the planner was never tuned on. ``--paper`` runs the paper's case instead.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from bench.common.datasets import HAMBURG_DATASETS, load_footprints, needed_data_root
from bench.common.timing import median, median_ratio
from bench.scenarios.hamburg_pairs import PairOutcome, Point, plan_pairs, sample_pairs
from bench.suites import paper
from bench.suites.hamburg_gaps import measure_gaps
from planner import Algorithm, PlannerConfig, PlanningMap, UAVConfig, build_map, warm_up

__all__ = ["VARIANTS", "Line", "margin_lines"]

_BANDLESS = 0.0  # danger_band_weight: the potential alone, before the danger band
VARIANTS: dict[str, PlannerConfig] = {
    "before (keep 0)": PlannerConfig(margin_keep=0.0, danger_band_weight=_BANDLESS),
    "keep 0, no detours": PlannerConfig(
        margin_keep=0.0, local_detours=False, danger_band_weight=_BANDLESS
    ),
    "keep 0.5": PlannerConfig(margin_keep=0.5, danger_band_weight=_BANDLESS),
    "keep 0.75": PlannerConfig(margin_keep=0.75, danger_band_weight=_BANDLESS),
    "keep 1, no band": PlannerConfig(danger_band_weight=_BANDLESS),
    "keep 1, band 0.05": PlannerConfig(danger_band_weight=0.05),
    "astar_apf (keep 1, band 0.1)": PlannerConfig(),
    "keep 1, band 0.25": PlannerConfig(danger_band_weight=0.25),
    "keep 1, length rule 1.01": PlannerConfig(max_length_ratio=1.01),
}


@dataclass(frozen=True)
class Line:
    """One variant over one map's sampling (ratios are medians of per-pair ratios)."""

    dataset: str
    sampling: str
    variant: str
    reached: int
    pairs: int
    clearance_vs_astar: float
    clearance_vs_smooth: float
    length_vs_smooth: float
    min_clearance_m: float
    danger_pooled: float
    below_required: int
    call_ms: float
    call_vs_first: float
    gap_median: float
    profile_gap_median: float

    def text(self) -> str:
        """The line as printed."""
        return (
            f"{self.dataset} | {self.sampling} | {self.variant} | {self.reached}/{self.pairs} | "
            f"clr/astar {self.clearance_vs_astar:.2f} | clr/smooth {self.clearance_vs_smooth:.2f}"
            f" | len/smooth {self.length_vs_smooth:.4f} | min clr {self.min_clearance_m:.2f} m | "
            f"danger pooled {100 * self.danger_pooled:.1f} % | below {self.below_required} | "
            f"call {self.call_ms:.1f} ms x{self.call_vs_first:.2f} | gap "
            f"{100 * self.gap_median:.2f} % | profile gap {100 * self.profile_gap_median:.2f} %"
        )


Planner = tuple[str, Algorithm, PlannerConfig]


def _plan(
    cities: Mapping[str, PlanningMap],
    pairs: Sequence[tuple[Point, Point]],
    sampling: str,
    uav: UAVConfig,
    planners: Sequence[Planner],
) -> list[PairOutcome]:
    """Every planner on every pair, pair by pair (each outcome's algorithm is the variant name).

    Each planner plans on its own copy of the map (``cities[name]``): a map keeps the derived
    grids of a few potentials only, so variants of different potentials planned in turn on one
    map would each rebuild their grids on every pair, and time that, where a service running
    one tuning keeps its grids.
    """
    outcomes: list[PairOutcome] = []
    for index, pair in enumerate(pairs):
        for name, algorithm, config in planners:
            found = plan_pairs(
                cities[name], [pair], sampling, uav=uav, algorithms=[algorithm], config=config
            )
            outcomes += [replace(o, pair=index, algorithm=name) for o in found]
    return outcomes


def _planners(variants: Sequence[str]) -> list[Planner]:
    """The two references, then the named ``astar_apf`` variants."""
    planners = [
        ("astar", Algorithm.ASTAR, PlannerConfig()),
        ("astar_smooth", Algorithm.ASTAR_SMOOTH, PlannerConfig()),
    ]
    return planners + [(name, Algorithm.ASTAR_APF, VARIANTS[name]) for name in variants]


def _line(
    key: tuple[str, str, str], outcomes: Sequence[PairOutcome], first: str, required: float
) -> Line:
    """One variant's line; ``first`` is the variant the call times are taken against."""
    dataset, sampling, name = key
    mine = {o.pair: o for o in outcomes if o.algorithm == name}
    ok = {p: o for p, o in mine.items() if o.reached}

    def ratio(other: str, field: str) -> float:
        theirs = {o.pair: o for o in outcomes if o.algorithm == other and o.reached}
        both = [p for p in ok if p in theirs]
        return median_ratio(
            [getattr(ok[p], field) for p in both], [getattr(theirs[p], field) for p in both]
        )

    length = sum(o.length_m for o in ok.values())
    inside = sum(o.length_m * o.danger_share for o in ok.values())
    gaps = [o.gap for o in ok.values() if math.isfinite(o.gap)]
    profile = [o.profile_gap for o in ok.values() if math.isfinite(o.profile_gap)]
    return Line(
        dataset,
        sampling,
        name,
        len(ok),
        len(mine),
        ratio("astar", "min_clearance_m"),
        ratio("astar_smooth", "min_clearance_m"),
        ratio("astar_smooth", "length_m"),
        median([o.min_clearance_m for o in ok.values()]),
        inside / length if length else math.nan,
        sum(min(o.min_clearance_m, o.shapely_clearance_m) < required - 1e-9 for o in ok.values()),
        median([o.call_ms for o in ok.values()]),
        ratio(first, "call_ms"),
        median(gaps),
        median(profile),
    )


def margin_lines(
    dataset: str,
    variants: Sequence[str],
    *,
    pairs: int,
    seed: int,
    gap_pairs: int,
    gap_variants: Sequence[str],
) -> list[Line]:
    """The lines of one map, both samplings."""
    root = needed_data_root()
    footprints = load_footprints(root, dataset)
    planners = _planners(variants)
    cities = {
        name: build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
        for name, _, _ in planners
    }
    uav = UAVConfig()
    required = uav.required_clearance_m
    lines = []
    for offset, sampling in enumerate(("anywhere", "open space")):
        chosen = sample_pairs(
            cities["astar"], pairs, seed + offset, required_m=required, open_space=bool(offset)
        )
        _plan(cities, chosen[:1], "warm-up", uav, planners)
        outcomes = _plan(cities, chosen, sampling, uav, planners)
        if gap_pairs:
            outcomes = measure_gaps(
                footprints,
                outcomes,
                algorithms=list(gap_variants),
                pairs=gap_pairs,
                workers=2,
                profile=True,
            )
        for name in [p[0] for p in planners[2:]]:
            lines.append(_line((dataset, sampling, name), outcomes, variants[0], required))
    return lines


def paper_lines(variants: Sequence[str]) -> list[Line]:
    """The lines of the paper's case (its five pairs, its small UAV; no gaps)."""
    planners = _planners(variants)
    cities = {
        name: build_map(paper.OBSTACLES, bounds=paper.BOUNDS, resolution=paper.RESOLUTION_M)
        for name, _, _ in planners
    }
    _plan(cities, paper.PAIRS[:1], "warm-up", paper.UAV, planners)
    outcomes = _plan(cities, paper.PAIRS, "paper", paper.UAV, planners)
    required = paper.UAV.required_clearance_m
    return [
        _line(("paper case", "five pairs", name), outcomes, variants[0], required)
        for name in variants
    ]


def main(argv: list[str] | None = None) -> None:
    """Print the lines as they come."""
    parser = argparse.ArgumentParser(prog="python -m bench.ab.margin")
    maps = list(HAMBURG_DATASETS)
    parser.add_argument("--maps", nargs="+", choices=maps, default=maps)
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--gap-pairs", type=int, default=0)
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument(
        "--gap-variants",
        nargs="+",
        choices=list(VARIANTS),
        default=["before (keep 0)", "keep 1, no band", "astar_apf (keep 1, band 0.1)"],
        help="whose gaps are measured (the costly measure)",
    )
    parser.add_argument("--paper", action="store_true", help="the paper's case only")
    args = parser.parse_args(argv)
    warm_up()
    if args.paper:
        for line in paper_lines(args.variants):
            print(line.text(), flush=True)
        return
    for dataset in args.maps:
        for line in margin_lines(
            dataset,
            args.variants,
            pairs=args.pairs,
            seed=args.seed,
            gap_pairs=args.gap_pairs,
            gap_variants=args.gap_variants,
        ):
            print(line.text(), flush=True)


if __name__ == "__main__":
    main()
