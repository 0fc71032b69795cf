"""Rendering the paper's case (its five pairs, the length rule's fallbacks) as Markdown."""

from __future__ import annotations

from collections import Counter

from bench.common.markdown import num, pct, table
from bench.suites.paper import (
    BOUNDS,
    CIRCLE,
    LENGTH_RULE_RATIO,
    RECTANGLE,
    RESOLUTION_M,
    UAV,
    PaperResults,
)

__all__ = ["paper_section"]


def _paper_rows(result: PaperResults) -> list[list[str]]:
    rows = [
        [
            f"{r.start} -> {r.goal}",
            num(r.astar_clearance_m, 3),
            num(r.smooth_clearance_m, 3),
            num(r.hybrid_clearance_m, 3),
            num(r.clearance_ratio, 2),
            num(r.clearance_ratio_astar, 2),
            f"{num(r.apf_clearance_m, 3)} ({r.apf_status})",
            num(r.ruled_clearance_m, 3),
        ]
        for r in result.rows
    ]
    rows.append(["median ratio", "", "", "", num(result.median_clearance_ratio, 2)] + [""] * 3)
    return rows


def _paper_length_rows(result: PaperResults) -> list[list[str]]:
    rows = [
        [
            f"{r.start} -> {r.goal}",
            num(r.astar_length_m, 2),
            num(r.smooth_length_m, 2),
            num(r.hybrid_length_m, 2),
            num(r.length_ratio, 3),
            num(r.length_ratio_astar, 3),
            f"{num(r.apf_length_m, 2)} ({r.apf_status})",
            num(r.shortest_at_required_m, 2),
            num(r.shortest_at_hybrid_clearance_m, 2),
            pct(r.hybrid_gap, 2),
            f"{num(r.ruled_length_m, 2)}: {r.rule.value}",
        ]
        for r in result.rows
    ]
    rows.append(["median ratio", "", "", "", num(result.median_length_ratio, 3)] + [""] * 6)
    return rows


def _paper_intro() -> list[str]:
    (cx, cy), radius, sides = CIRCLE
    return [
        "## 3. The paper's case (our reconstruction)",
        "",
        "The paper's figure is not available to us; this is our reconstruction, chosen so that the",
        "straight line of each of the five pairs is blocked:",
        "",
        f"- bounds {BOUNDS} m, grid resolution {RESOLUTION_M} m;",
        f"- obstacle 1: the rectangle x in [{RECTANGLE[0]}, {RECTANGLE[2]}], "
        f"y in [{RECTANGLE[1]}, {RECTANGLE[3]}];",
        f"- obstacle 2: a regular {sides}-gon with its vertices on the circle of centre "
        f"({cx}, {cy}) and radius {radius};",
        f"- UAV radius {UAV.radius_m} m, safety distance {UAV.safety_distance_m} m (required "
        f"clearance {UAV.required_clearance_m} m), speed {UAV.speed_mps} m/s;",
        "- planner defaults otherwise (attraction gain 5, danger distance 6 m as in the paper; "
        "no length rule).",
        "",
        "Ratios are against `astar_smooth` (the baseline a user would pick instead), with plain",
        "`astar` beside. The last column is `astar_apf` **with the length rule**",
        f"(`max_length_ratio={LENGTH_RULE_RATIO}` against `astar_smooth`) and the fallback it took",
        "on that pair, as the planner reports it (`metrics.length_rule`; the chain: full; no",
        "detours; potential at 1/4; at 1/16; else the baseline). Beside each length: the",
        "shortest length possible at the",
        "required clearance and at astar_apf's own minimum clearance (exact,",
        "`bench/references/visibility.py`).",
        "",
    ]


def paper_section(results: list[PaperResults]) -> list[str]:
    """Section 3: Tables 1 and 2 per danger distance, with the length rule's fallbacks."""
    lines = _paper_intro()
    for result in results:
        title = (
            "the paper's settings"
            if result is results[0]
            else "sensitivity check, not the paper's settings"
        )
        lines += [f"### Danger distance {result.danger_distance_m:g} m ({title})", ""]
        lines += ["Table 1: minimum obstacle distance (m)", ""]
        lines += table(
            [
                "pair",
                "astar",
                "astar_smooth",
                "astar_apf",
                "astar_apf / astar_smooth",
                "astar_apf / astar",
                "apf",
                "astar_apf with the length rule",
            ],
            _paper_rows(result),
        )
        lines += ["Table 2: path length (m)", ""]
        lines += table(
            [
                "pair",
                "astar",
                "astar_smooth",
                "astar_apf",
                "astar_apf / astar_smooth",
                "astar_apf / astar",
                "apf",
                "shortest at required clearance",
                "shortest at astar_apf's clearance",
                "astar_apf gap",
                "astar_apf with the length rule: length, fallback",
            ],
            _paper_length_rows(result),
        )
        lines += [
            f"The length rule changed the plan on {result.rule_fired} of {len(result.rows)} "
            "pairs: "
            + ", ".join(
                f"{action} {count}"
                for action, count in Counter(r.rule.value for r in result.rows).items()
            )
            + ".",
            "",
        ]
    return lines
