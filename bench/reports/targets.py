"""The targets table of issue 8 ("What it must reach"), from whatever suites ran."""

from __future__ import annotations

from collections.abc import Sequence

from bench.common.markdown import num, pct, table, verdict
from bench.suites.ablation import AblationResults
from bench.suites.completeness import BELOW, GRID_ALGORITHMS, CompletenessResults
from bench.suites.hamburg import HamburgResults
from bench.suites.movingai import MovingAIResults
from bench.suites.paper import PaperResults

__all__ = ["targets_section"]

TIMED_MAP = "hamburg_1km2"  # the map issue 8's timing targets are stated on
Row = list[str]


def _movingai(results: MovingAIResults) -> list[Row]:
    total = sum(r.scenarios for r in results.exactness)
    exact = sum(r.exact for r in results.exactness)
    overall = results.pyastar2d[-1]
    return [
        [
            "A* length = optimum on Moving AI",
            "100 %",
            f"{exact} / {total}",
            verdict(exact == total),
        ],
        [
            "A* time / pyastar2d, 1024 maps (median of per-query ratios; search on the map's "
            f"prepared grid; whole `astar_grid` call on a bare grid: {num(overall.call_ratio)})",
            "<= 0.5",
            num(overall.ratio),
            verdict(overall.ratio <= 0.5),
        ],
    ]


def _timing(result: HamburgResults) -> list[Row]:
    rows = [
        [
            f"`{result.dataset}` map build (rasterise + fields), median",
            "<= 250 ms",
            f"{num(result.build.median_ms, 0)} ms",
            verdict(result.build.median_ms <= 250),
        ]
    ]
    for row in result.rows:
        if row.algorithm != "astar_apf":
            continue
        rows.append(
            [
                f"`{result.dataset}` ({row.sampling}) astar_apf warm whole call, median / p90 "
                f"(search: {num(row.median_planning_ms, 1)} / {num(row.p90_planning_ms, 1)} ms)",
                "<= 10 / 20 ms",
                f"{num(row.median_call_ms, 1)} / {num(row.p90_call_ms, 1)} ms",
                verdict(row.median_call_ms <= 10 and row.p90_call_ms <= 20),
            ]
        )
    return rows


def _quality(result: HamburgResults) -> list[Row]:
    rows = []
    gaps = {r.sampling: r for r in result.rows if r.algorithm == "astar_apf"}
    for ratio in result.ratio_rows:
        if (ratio.algorithm, ratio.baseline) != ("astar_apf", "astar_smooth"):
            continue
        where = f"`{result.dataset}` ({ratio.sampling})"
        gap = gaps[ratio.sampling].gap_median
        rows += [
            [
                f"{where} min clearance astar_apf / astar_smooth",
                ">= 1.5",
                num(ratio.min_clearance_ratio),
                verdict(ratio.min_clearance_ratio >= 1.5),
            ],
            [
                f"{where} length astar_apf / astar_smooth",
                "<= 1.02",
                num(ratio.length_ratio, 3),
                verdict(ratio.length_ratio <= 1.02),
            ],
            [
                f"{where} astar_apf median gap to shortest at same clearance",
                "<= 1 %",
                pct(gap, 2),
                verdict(gap <= 0.01),
            ],
        ]
    return rows


def _violations(
    hamburg: Sequence[HamburgResults],
    paper: list[PaperResults] | None,
    ablation: AblationResults | None,
    completeness: CompletenessResults | None,
) -> list[Row]:
    counted: list[tuple[str, int, int]] = []
    if hamburg:
        rows = [r for h in hamburg for r in h.rows]
        counted.append(
            ("Hamburg suite", sum(r.violations for r in rows), sum(r.checked for r in rows))
        )
    if ablation:
        counted.append(
            (
                "ablation",
                sum(r.violations for r in ablation.rows),
                sum(r.reached for r in ablation.rows),
            )
        )
    if paper:
        counted.append(
            ("paper case", sum(p.violations for p in paper), sum(p.paths for p in paper))
        )
    if completeness:
        bad = sum(r.failures.get(BELOW, 0) for r in completeness.rows)
        counted.append(
            (
                "completeness suite (on joined pairs)",
                bad,
                sum(r.joined_required for r in completeness.rows),
            )
        )
    return [
        [
            f"{name}: paths below the required clearance",
            "0",
            f"{bad} (of {paths})",
            verdict(bad == 0),
        ]
        for name, bad, paths in counted
    ]


def _completeness(results: CompletenessResults) -> list[Row]:
    """Per map: the pairs joined at required + one cell that each grid planner solved."""
    cell = results.required_clearance_m + results.cell_m
    rows: list[Row] = []
    for dataset in results.datasets:
        mine = [r for r in results.rows if r.dataset == dataset and r.algorithm in GRID_ALGORITHMS]
        rows.append(
            [
                f"`{dataset}` pairs joined at {num(cell, 1)} m solved by "
                + " / ".join(r.algorithm for r in mine),
                "100 %",
                ", ".join(f"{r.solved_cell}/{r.joined_cell}" for r in mine),
                verdict(all(r.solved_cell == r.joined_cell for r in mine)),
            ]
        )
    return rows


def targets_section(
    movingai: MovingAIResults | None,
    hamburg: Sequence[HamburgResults],
    paper: list[PaperResults] | None,
    ablation: AblationResults | None,
    completeness: CompletenessResults | None,
) -> list[str]:
    """The issue-8 targets that the suites that ran can tell, each with its verdict."""
    rows: list[Row] = []
    if movingai:
        rows += _movingai(movingai)
    for result in hamburg:
        if result.dataset == TIMED_MAP:
            rows += _timing(result)
    for result in hamburg:
        rows += _quality(result)
    rows += _violations(hamburg, paper, ablation, completeness)
    if completeness:
        rows += _completeness(completeness)
    if not rows:
        return []
    return ['## Targets (issue 8, "What it must reach")', ""] + table(
        ["target", "bar", "measured", "verdict"], rows
    )
