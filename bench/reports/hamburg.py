"""Rendering the Hamburg suite (every footprint set) as Markdown."""

from __future__ import annotations

from collections.abc import Sequence

from bench.common.markdown import num, pct, table
from bench.suites.hamburg import HamburgResults
from bench.suites.hamburg_summary import AlgorithmRow, RatioRow

__all__ = ["hamburg_section"]

_ALGORITHM_HEADERS = [
    "planner",
    "reached",
    "length m",
    "min clearance m",
    "mean clearance m",
    "length within 6 m (median / pooled)",
    "search ms",
    "search ms p90",
    "call ms",
    "call ms p90",
    "expanded",
    "min clearance at an endpoint",
    "violations / paths",
    "clearance check m",
    "gap paths",
    "gap median",
    "gap p90",
    "profile gap median",
]
_RATIO_HEADERS = [
    "ratio",
    "pairs",
    "length (median)",
    "min clearance (median)",
    "mean clearance (median)",
    "search time (median)",
    "call time (median)",
    "pairs longer",
    "pairs less clear",
    "min clearance ratio p10 / p90",
]


def _algorithm_rows(rows: Sequence[AlgorithmRow]) -> list[list[str]]:
    return [
        [
            r.algorithm,
            f"{r.reached} / {r.pairs} ({num(r.success_percent, 1)} %)",
            num(r.median_length_m, 1),
            num(r.median_min_clearance_m, 2),
            num(r.median_mean_clearance_m, 2),
            f"{pct(r.median_danger_share, 0)} / {pct(r.danger_share_pooled, 0)}",
            num(r.median_planning_ms, 1),
            num(r.p90_planning_ms, 1),
            num(r.median_call_ms, 1),
            num(r.p90_call_ms, 1),
            num(r.median_expanded, 0),
            pct(r.endpoint_capped, 0),
            f"{r.violations} / {r.checked}",
            f"{r.clearance_disagreement_m:.1e}",
            f"{r.gap_paths}" + (f" ({r.gap_missing} without reference)" if r.gap_missing else ""),
            pct(r.gap_median, 2),
            pct(r.gap_p90, 2),
            pct(r.profile_gap_median, 2),
        ]
        for r in rows
    ]


def _ratio_rows(rows: Sequence[RatioRow]) -> list[list[str]]:
    return [
        [
            f"{r.algorithm} / {r.baseline}",
            str(r.pairs),
            num(r.length_ratio, 3),
            num(r.min_clearance_ratio, 3),
            num(r.mean_clearance_ratio, 3),
            num(r.planning_time_ratio, 2),
            num(r.call_time_ratio, 2),
            pct(r.longer_share),
            pct(r.less_clear_share),
            f"{num(r.min_clearance_ratio_p10)} / {num(r.min_clearance_ratio_p90)}",
        ]
        for r in rows
    ]


def _method(first: HamburgResults, datasets: int) -> list[str]:
    return [
        f"## 2. Hamburg: {datasets} OpenStreetMap footprint sets",
        "",
        "Each footprint set (`bench/common/datasets.py` `HAMBURG_DATASETS`) is projected to "
        "metres and "
        "rasterised on a 1 m grid; the map build (`planner.build_map`: validation, "
        "rasterisation, clearance field) is timed as the median of a few builds.",
        "",
        f"{first.pairs_per_sampling} seeded start-goal pairs per sampling and map, at cell "
        "centres of the largest connected free region at the required clearance "
        f"({num(first.required_clearance_m, 1)} m: UAV radius 0.5 m + safety distance 0.6 m). "
        "The region is 4-connected (`scipy.ndimage.label` default): our A* never cuts a corner, "
        "so cells that touch only diagonally are not joined by a step.",
        "",
        "- **anywhere**: any free cell of that region. A start or goal may sit in a narrow "
        "passage, where no path can keep much clearance near it.",
        "- **open space**: cells with clearance >= the 6 m danger distance (depots and drop "
        "points in streets and yards).",
        "",
        "For each pair `astar`, `apf`, `astar_smooth`, `astar_apf` run one after the other "
        "(`planner.plan` on the built map, defaults, warm: kernels compiled and the map's derived "
        "fields cached). **`astar_smooth`** (plain A* with the same clearance-keeping shortcuts) "
        "is the baseline of the headline ratios: it is what a user would pick instead of "
        "`astar_apf`; plain `astar` (grid path, no shortcuts) and `apf` stay beside it. Medians "
        "are over the paths that reached the goal. **search ms** is `metrics.planning_ms` (the "
        "planner's time before measuring); **call ms** is the wall time around `planner.plan` "
        "as a user times it (endpoint checks and exact metrics included). Minimum clearance is "
        "`metrics.min_clearance_m` (the planner's exact edge index); the bench checks it "
        "independently with shapely (`World.polyline_clearance`, 0 for a path that crosses a "
        "building): **clearance check** is the largest difference between the two. **Mean "
        "clearance** and **length within 6 m** are the planner's length-weighted "
        "`metrics.mean_clearance_m` and `metrics.danger_share` (pieces <= 0.5 m, exact distance "
        "at each middle). Violations count every returned path (also apf's partial ones) whose "
        "smaller of the two minimum clearances is below the required. "
        '"Min clearance at an endpoint" is the share of reached '
        "paths whose minimum clearance is that of the start or the goal: no planner can do "
        "better on those.",
        "",
    ]


def _gap_note(results: Sequence[HamburgResults]) -> list[str]:
    lines = [
        "### The gap: length over the shortest length at the same clearance",
        "",
        "For every path that reached the goal, with minimum clearance c, the reference is the",
        "Euclidean shortest path from start to goal that keeps c from every building: the shortest",
        "path around the footprints buffered by c (merged with a union, courtyard holes kept,",
        "within the map bounds). It is solved exactly by `bench/references/visibility.py`: A*",
        "over the visibility graph of the buffers' convex corners, edges built lazily along",
        "bitangent lines only, and only corners inside the ellipse of paths no longer than the",
        "planner's own path.",
        "The gap is the costly measure, so it is taken for astar_apf and astar_smooth only, on",
        f"the first {results[0].gap_pairs} pairs of each sampling and map.",
        "The buffers are taken at c - 0.02 m - 1 mm, 16 segments per quarter circle, simplified",
        "with a 0.02 m tolerance, so they lie inside the true c-buffer: the reference is never",
        "longer than the true one and the gap is never understated. Gap = length / reference - 1.",
        "",
        "The **profile gap** (issue 23) follows the objective: its reference keeps from each 1 m",
        "piece of wall what the path kept from it, capped at the 6 m danger distance",
        "(`bench/references/profile.py`; the same tolerances), so a path that keeps 6 m where",
        "the street allows is compared with the shortest path that does too, not with one",
        "that hugs every wall at its minimum.",
        "",
    ]
    checks = [r for r in results if r.crosscheck is not None]
    if not checks:
        lines += [
            "Cross-check with extremitypathfinder: not run (the package is not installed; it "
            "needs numpy < 2). `tests/bench/test_visibility.py` runs it where it is.",
            "",
        ]
    else:
        check = checks[0].crosscheck
        assert check is not None
        lines += [
            f"Cross-check on `{checks[0].dataset}`: on the {check.paths} shortest astar_apf paths "
            f"({check.over_budget} of them stopped past extremitypathfinder's budget of "
            f"{num(check.budget_s, 0)} s; its time grows fast with the corners in a path's "
            "ellipse), extremitypathfinder (`PolygonEnvironment.store(boundary, holes)` on the "
            "free part of the same ellipse, `find_shortest_path`) and our visibility graph, on "
            "the same (coarser: 0.1 m, 8 segments) buffers, differ by at most "
            f"{check.max_abs_difference_m:.1e} m; median time {num(check.ours_median_ms, 0)} ms "
            f"(ours) against {num(check.extremitypathfinder_median_ms, 0)} ms.",
            "",
        ]
    return lines


def _dataset(results: HamburgResults) -> list[str]:
    build = results.build
    lines = [
        f"### `{results.dataset}`",
        "",
        f"{build.obstacles} building polygons, a 1 m grid of {build.cells[0]} x {build.cells[1]} "
        f"cells; map build median **{num(build.median_ms, 0)} ms** over {build.builds} builds "
        f"(min {num(build.min_ms, 0)}, max {num(build.max_ms, 0)}). Largest free region: "
        f"{results.region_cells[0]:,} cells 4-connected ({results.region_cells[1]:,} "
        "8-connected). Median straight-line distance of the pairs: "
        + ", ".join(f"{k} {num(v, 0)} m" for k, v in results.median_straight_m.items())
        + ".",
        "",
    ]
    for sampling in dict.fromkeys(r.sampling for r in results.rows):
        lines += [f"#### {results.dataset}, sampling: {sampling}", ""]
        lines += table(
            _ALGORITHM_HEADERS,
            _algorithm_rows([r for r in results.rows if r.sampling == sampling]),
        )
        lines += ["Per-pair ratios over the pairs both planners reached:", ""]
        lines += table(
            _RATIO_HEADERS,
            _ratio_rows([r for r in results.ratio_rows if r.sampling == sampling]),
        )
    lines += [
        "How much clearance the pairs allow (bottleneck: the largest c, in 0.1 m steps, at "
        "which start and goal cells stay 4-connected through cells that keep c; a grid estimate "
        "within about a cell of the best minimum clearance any path could keep):",
        "",
    ]
    lines += table(
        [
            "sampling",
            "pairs",
            "bottleneck m (median)",
            "astar_apf min clearance / bottleneck (median)",
            "pairs whose bottleneck >= 1.5 x astar_smooth's clearance",
        ],
        [
            [
                r.sampling,
                str(r.pairs),
                num(r.median_bottleneck_m, 1),
                num(r.median_share_taken, 2),
                pct(r.share_allowing_target),
            ]
            for r in results.bottleneck_rows
        ],
    )
    return lines


def hamburg_section(results: Sequence[HamburgResults]) -> list[str]:
    """Section 2: the method once, then every footprint set's tables."""
    if not results:
        return []
    lines = _method(results[0], len(results))
    for one in results:
        lines += _dataset(one)
    return lines + _gap_note(results)
