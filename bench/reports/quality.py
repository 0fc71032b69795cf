"""Rendering the ablation and the completeness suites as Markdown."""

from __future__ import annotations

from bench.common.markdown import num, pct, table
from bench.suites.ablation import AblationResults, AblationRow
from bench.suites.ablation_variants import LENGTH_RULE_RATIO, RULE_NAME
from bench.suites.completeness import CompletenessResults

__all__ = ["ablation_section", "completeness_section"]


def _rule_note(row: AblationRow) -> str:
    if not row.rule_actions:
        return ""
    return ", ".join(f"{action} {count}" for action, count in sorted(row.rule_actions.items()))


def _ablation_rows(rows: list[AblationRow]) -> list[list[str]]:
    return [
        [
            r.variant,
            f"{r.reached} / {r.pairs}",
            num(r.length_ratio, 3),
            num(r.min_clearance_ratio, 2),
            num(r.mean_clearance_ratio, 2),
            num(r.mean_clearance_m, 1),
            pct(r.danger_share_median, 0),
            pct(r.danger_share_pooled, 0),
            f"{num(r.planning_ms, 1)} / {num(r.planning_ms_p90, 1)}",
            f"{num(r.call_ms, 1)} / {num(r.call_ms_p90, 1)}",
            num(r.call_time_ratio, 2),
            num(r.detours_kept_mean, 1),
            str(r.violations),
            _rule_note(r),
        ]
        for r in rows
    ]


def ablation_section(results: AblationResults) -> list[str]:
    """Section: which part of astar_apf buys what, per map and sampling."""
    lines = [
        "## 5. Ablation: which part of astar_apf buys what",
        "",
        f"On {results.pairs_per_sampling} seeded pairs per sampling and map (the Hamburg suite's "
        "sampling and seeds), ten variants plan each pair one after the other, each on its own "
        "copy of the map (`bench/suites/ablation_variants.py`): **astar_smooth** (plain A* + "
        "clearance-keeping shortcuts, the baseline); **+ potential** (`astar_apf`, "
        "`local_detours=False`, grid floors: `margin_keep=0`, no danger band); **+ detours "
        "(grid floors)** (`astar_apf` before issue 23); **+ exact floors** (each stretch keeps "
        "its exact clearance up to the danger distance, `margin_keep=1`, and the detours do not "
        "run); **+ danger band** (`astar_apf` defaults: each metre within the danger distance "
        "costs the search `danger_band_weight`, 0.1, more); **+ length rule** "
        f"(`max_length_ratio={LENGTH_RULE_RATIO}`); "
        'the second and third with the old **"bottleneck"** shortcut rule '
        '(`shortcut_keeps="bottleneck"`: a shortcut need only keep the whole path\'s minimum '
        'clearance, instead of each stretch\'s own, the default "stretch"); and **astar_smooth** '
        'and **astar_apf** again with **full search** (`grid_search="full"`: exact A* over '
        "the whole grid instead of the default corridor search, `planner/search/corridor.py`: "
        "a route "
        "over 4 x 4 blocks first, then A* in the cells of the blocks within one block of it), "
        "which says what the corridor costs in path quality.",
        "",
        "Ratios are medians of per-pair ratios against astar_smooth on the pairs both reached. "
        "Mean clearance and the share of length within the 6 m danger distance are the "
        "planner's length-weighted metrics; minimum clearance is the smaller of the planner's "
        "and shapely's; the share is given as the median over paths "
        "and pooled over all paths' length. Times: median / p90 of the search "
        "(`metrics.planning_ms`) and of the whole call (wall time around `planner.plan`). "
        f"For **{RULE_NAME}** the last column says what the rule did on each pair, as the "
        "planner reports it (`metrics.length_rule`).",
        "",
    ]
    headers = [
        "variant",
        "reached",
        "length",
        "min clearance",
        "mean clearance",
        "mean clearance m",
        "within 6 m (median)",
        "within 6 m (pooled)",
        "search ms median / p90",
        "call ms median / p90",
        "call time",
        "detours kept (mean)",
        "below required",
        "length rule",
    ]
    for dataset in results.datasets:
        for sampling in dict.fromkeys(r.sampling for r in results.rows if r.dataset == dataset):
            rows = [r for r in results.rows if (r.dataset, r.sampling) == (dataset, sampling)]
            lines += [f"### `{dataset}`, {sampling}", ""]
            lines += table(headers, _ablation_rows(rows))
    return lines


def _endpoint_lines(results: CompletenessResults) -> list[str]:
    """The valid endpoints the grid refused before checked legs joined them, and now."""
    if not results.endpoints:
        return []
    lines = [
        "Endpoints (all the sampled points above, each valid: exact clearance >= "
        f"{num(results.required_clearance_m, 1)} m, inside the bounds): refused before = its "
        "own cell is not free on the whole-square grid (what answered `point_in_margin` "
        "before); refused now = no straight leg that keeps the clearance joins it to a node of "
        "the move grid within 3 cells (`point_not_joined`).",
        "",
    ]
    rows = [
        [
            f"`{e.dataset}`",
            str(e.points),
            f"{e.refused_before} ({pct(e.refused_before / e.points)})",
            f"{e.refused_now} ({pct(e.refused_now / e.points)})",
        ]
        for e in results.endpoints
    ]
    total = [sum(e.points for e in results.endpoints)]
    total += [sum(e.refused_before for e in results.endpoints)]
    total += [sum(e.refused_now for e in results.endpoints)]
    rows.append(
        [
            "all maps",
            str(total[0]),
            f"{total[1]} ({pct(total[1] / total[0])})",
            f"{total[2]} ({pct(total[2] / total[0])})",
        ]
    )
    return lines + table(["map", "valid endpoints", "refused before", "refused now"], rows)


def completeness_section(results: CompletenessResults) -> list[str]:
    """Section: the share of exactly joined pairs each planner solves, and the misses."""
    required = results.required_clearance_m
    cell = required + results.cell_m
    lines = [
        "## 6. Completeness against exact free space",
        "",
        f"{results.pairs_per_map} seeded pairs per map (`bench/suites/completeness.py`), points "
        f"uniform in the map bounds that keep {num(required, 1)} m from every building (exact "
        "distance; not on the grid, not restricted to one region). shapely decides whether "
        "start and goal are joined in the free space at c: the bounds minus the buildings grown "
        "by c, split into connected parts; joined = one part covers both points. The grown "
        "buildings are drawn with 16 segments per quarter circle at radius c / cos(pi/64), so "
        "they cover the true c-buffer: a pair called joined is joined. c is the required "
        f"clearance ({num(required, 1)} m) and the required clearance plus one grid cell "
        f"({num(cell, 1)} m on the {num(results.cell_m, 0)} m grid). A planner solves a pair "
        "when it reaches the goal with a path that keeps the required clearance (exact). "
        "Unsolved pairs are counted by outcome (a status or the error code; `point_not_joined`: "
        "the point keeps the clearance but no straight leg that keeps it reaches a grid node "
        "within 3 cells). The grid planners search the cells whose whole square keeps the "
        "required clearance first and, where those hold no path, the move grid "
        "(`planner/search/moves.py`: cell centres that keep the required clearance, and the steps "
        "between them whose segment provably keeps it), on which every pair joined at the "
        "required clearance plus 0.82 of a cell is joined.",
        "",
    ]
    rows = [
        [
            f"`{r.dataset}`",
            r.algorithm,
            str(r.pairs),
            f"{r.solved_required} / {r.joined_required} ({pct(r.share_required)})",
            f"{r.solved_cell} / {r.joined_cell} ({pct(r.share_cell)})",
            str(r.solved_not_joined),
            ", ".join(f"{k} {v}" for k, v in sorted(r.failures.items())) or "none",
        ]
        for r in results.rows
    ]
    lines += table(
        [
            "map",
            "planner",
            "pairs",
            f"solved / joined at {num(required, 1)} m",
            f"solved / joined at {num(cell, 1)} m",
            "solved though not joined",
            f"unsolved at {num(required, 1)} m, by outcome",
        ],
        rows,
    )
    if results.misses:
        lines += [
            f"Pairs joined at {num(cell, 1)} m that a grid planner did not solve (coordinates in "
            "the local metric frame of `bench.common.datasets.load_footprints`; endpoint "
            "clearance: the "
            "smaller exact clearance of start and goal; bottleneck: the largest clearance, in "
            f"0.05 m steps up to {num(cell + 2 * results.cell_m, 1)} m, at which shapely still "
            "joins them, diagnosed where any grid planner missed):",
            "",
        ]
        lines += table(
            [
                "map",
                "planner",
                "start (x, y) m",
                "goal (x, y) m",
                "outcome",
                "endpoint clearance m",
                "bottleneck m",
            ],
            [
                [
                    f"`{m.dataset}`",
                    m.algorithm,
                    f"({m.start[0]:.2f}, {m.start[1]:.2f})",
                    f"({m.goal[0]:.2f}, {m.goal[1]:.2f})",
                    m.outcome,
                    num(m.endpoint_clearance_m, 2),
                    num(m.bottleneck_m, 2),
                ]
                for m in results.misses
            ],
        )
    else:
        lines += [
            f"Every pair joined at {num(cell, 1)} m was solved by astar_apf, astar_smooth and "
            "astar on every map.",
            "",
        ]
    return lines + _endpoint_lines(results)
