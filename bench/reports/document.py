"""Rendering the suites' results as the Markdown of BENCHMARKS.md (tables, targets, notes)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from bench.common.markdown import num as _num
from bench.common.markdown import pct as _pct
from bench.common.markdown import table as _table
from bench.reports.fleet import fleet_section, fleet_targets
from bench.reports.hamburg import hamburg_section
from bench.reports.moving import moving_section, moving_targets
from bench.reports.overload import overload_section, overload_targets
from bench.reports.paper import paper_section
from bench.reports.quality import ablation_section, completeness_section
from bench.reports.service import service_section, service_targets
from bench.reports.targets import targets_section
from bench.suites.ablation import AblationResults
from bench.suites.completeness import CompletenessResults
from bench.suites.fleet import FleetSuiteResults
from bench.suites.hamburg import HamburgResults
from bench.suites.moving import MovingResults
from bench.suites.movingai import MovingAIResults
from bench.suites.movingai_peers import PeerRow
from bench.suites.overload import OverloadResults
from bench.suites.paper import PaperResults
from bench.suites.service import ServiceResults

__all__ = ["RunInfo", "render"]


@dataclass(frozen=True)
class RunInfo:
    """How, when and where the run was made."""

    command: str
    date: str
    machine: list[tuple[str, str]]
    versions: list[tuple[str, str]]
    seconds: dict[str, float]
    quick: bool


def _peer_rows(rows: Sequence[PeerRow]) -> list[list[str]]:
    return [
        [
            r.maps,
            str(r.queries),
            _num(r.ours_ms, 2),
            _num(r.peer_ms, 2),
            _num(r.ratio, 3),
            _num(r.call_ratio, 3),
            _pct(r.ours_exact),
            _pct(r.peer_optimal),
            _pct(r.peer_corner_cutting),
            _pct(r.peer_length_excess, 2),
        ]
        for r in rows
    ]


def _movingai(results: MovingAIResults) -> list[str]:
    lines = ["## 1. Moving AI street maps", ""]
    lines += [
        "A* exactness: `planner.planning.astar_grid(~free, start, goal)` against each scenario's",
        "optimal octile length (last column of the `.scen` file), within 1e-6.",
        "",
    ]
    lines += _table(
        ["map size", "maps", "scenarios", "exact", "% exact", "max abs error", "which scenarios"],
        [
            [
                str(r.size),
                str(r.maps),
                str(r.scenarios),
                str(r.exact),
                _num(r.percent_exact, 2),
                f"{r.max_error:.1e}",
                r.which,
            ]
            for r in results.exactness
        ],
    )
    headers = [
        "map",
        "queries",
        "ours ms (median)",
        "peer ms (median)",
        "ours / peer (median of per-query ratios)",
        "ours whole astar_grid call / peer",
        "ours exact",
        "peer = optimum",
        "peer cuts corners",
        "peer length / optimum - 1 (median)",
    ]
    lines += [
        f"### Speed against pyastar2d ({results.queries_per_1024_map} seeded queries per 1024 map)",
        "",
        "Each query runs ours, then pyastar2d, on the same grid (`np.inf` for blocked cells,",
        "`allow_diagonal=True`); both were warmed on the map first. Ours is a search on the",
        "grid prepared once per map (`SearchGrid.of(free)`, outside the timing), as the planner",
        "searches its map; pyastar2d has nothing to prepare and is timed as its whole call. The",
        "whole `planner.planning.astar_grid(blocked, ...)` call on the bare grid (padding, move",
        "table and fresh working arrays every call) is timed as well, in its own column.",
        "",
    ]
    lines += _table(headers, _peer_rows(results.pyastar2d))
    lines += [
        f"### Speed against scikit-image `MCP_Geometric` ({results.mcp_queries_per_1024_map} "
        "queries per 1024 map, the first of the same sample)",
        "",
        "`MCP_Geometric(costs, fully_connected=True)` with cost 1 on free cells and `np.inf` on",
        "blocked ones, built once per map outside the timing (in MCP's favour); a timed query is",
        "`find_costs(starts=[start], ends=[goal], find_all_ends=True)` then `traceback(goal)`.",
        "MCP is a Dijkstra-like front without a heuristic, so it is timed on this smaller sample.",
        'Its "length" is its own cost to the goal.',
        "",
    ]
    lines += _table(headers, _peer_rows(results.mcp))
    pyastar = results.pyastar2d[-1]
    mcp = results.mcp[-1]
    lines += [
        "What the peers compute (measured above, not assumed):",
        "",
        f"- **pyastar2d** charges a diagonal step the same as a straight one (the weight of the "
        f"cell entered; on an empty grid its path along one row zig-zags), so its paths are "
        f"shortest in steps, not in octile length: "
        f"{_pct(pyastar.peer_optimal)} of its paths have the optimal octile length, its median "
        f"excess is {_pct(pyastar.peer_length_excess, 2)}, and {_pct(pyastar.peer_corner_cutting)} "
        f"of its paths cut a corner (a diagonal step past a blocked cell), which the Moving AI "
        f"optima and our A* forbid. It solves an easier, different problem; the time ratio is "
        f"still the like-for-like cost of answering the same query.",
        f"- **MCP_Geometric** (8-connected) allows corner cutting too: "
        f"{_pct(mcp.peer_corner_cutting)} of its paths cut a corner, so its costs are at or "
        f"below the no-corner-cutting optimum (median {_pct(mcp.peer_length_excess, 3)} "
        f"against it; {_pct(mcp.peer_optimal)} equal it).",
        "",
    ]
    return lines


@dataclass(frozen=True)
class SuiteResults:
    """What each suite of one run measured, by the suite's name (None: not run or failed)."""

    movingai: MovingAIResults | None = None
    hamburg: Sequence[HamburgResults] | None = None
    paper: list[PaperResults] | None = None
    service: ServiceResults | None = None
    ablation: AblationResults | None = None
    completeness: CompletenessResults | None = None
    moving: MovingResults | None = None
    fleet: FleetSuiteResults | None = None
    overload: OverloadResults | None = None
    city: list[str] | None = None  # that suite's Markdown lines


def render(info: RunInfo, results: SuiteResults) -> str:
    """The whole BENCHMARKS.md text."""
    lines = _head(info)
    lines += _targets(results)
    lines += _sections(results)
    return "\n".join(lines).rstrip("\n") + "\n"


def _head(info: RunInfo) -> list[str]:
    lines = ["# skyroute benchmarks", ""]
    if info.quick:
        lines += ["**Quick smoke run: small samples; these are not the published figures.**", ""]
    lines += [
        "Made by one command, from the project root, with the benchmark data in",
        "`../shared/benchmarks` (or `SKYROUTE_BENCH_DATA`) and the `bench` extra installed",
        "(`pip install -e '.[bench]'`):",
        "",
        "```",
        info.command,
        "```",
        "",
        "(`--quick` for a smoke run of a few minutes, `--only "
        "movingai|hamburg|paper|service|overload|ablation|completeness|moving|fleet|city` for one "
        "suite; those print to stdout unless `--output` is given.)",
        "",
        f"Date: {info.date}. Wall time: "
        + ", ".join(f"{name} {seconds / 60:.1f} min" for name, seconds in info.seconds.items())
        + ".",
        "",
    ]
    lines += _table(["machine", ""], [[k, v] for k, v in info.machine])
    lines += _table(["package", "version"], [[k, v] for k, v in info.versions])
    lines += [
        "**Load caveat**: timings come from 2 cores, with the load average at the start and the",
        "end in the table above; anything else running on the machine then (another build or",
        "test run) raises absolute times, and two full runs on the same idle machine differ by",
        "up to about 20 % in the medians of a few ms. Every comparison is therefore made side by",
        "side within one run, query by query (ours, then the peer; the planners or variants one",
        "after the other on each pair), and reported as a median of per-query ratios, which load",
        "affects far less than the times.",
        "",
    ]
    return lines


def _targets(results: SuiteResults) -> list[str]:
    lines = targets_section(
        results.movingai,
        results.hamburg or [],
        results.paper,
        results.ablation,
        results.completeness,
    )
    if results.service:
        lines += service_targets(results.service)
    if results.moving:
        lines += ['## Targets (issue 6, "What it must reach")', ""]
        lines += _table(["target", "bar", "measured", "verdict"], moving_targets(results.moving))
    if results.overload:
        lines += ['## Targets (issue 9, "What it must reach")', ""]
        lines += _table(
            ["target", "bar", "measured", "verdict"], overload_targets(results.overload)
        )
    if results.fleet:
        lines += ['## Targets (issue 10, "What it must reach")', ""]
        lines += _table(["target", "bar", "measured", "verdict"], fleet_targets(results.fleet))
    return lines


def _sections(results: SuiteResults) -> list[str]:
    lines: list[str] = []
    if results.movingai:
        lines += _movingai(results.movingai)
    if results.hamburg:
        lines += hamburg_section(results.hamburg)
    if results.paper:
        lines += paper_section(results.paper)
    if results.service:
        lines += service_section(results.service)
    if results.ablation:
        lines += ablation_section(results.ablation)
    if results.completeness:
        lines += completeness_section(results.completeness)
    if results.overload:
        lines += overload_section(results.overload)
    if results.moving:
        lines += moving_section(results.moving)
    if results.fleet:
        lines += fleet_section(results.fleet)
    if results.city:
        lines += ["## 8. City maps (issue 18)", "", *CITY_PREAMBLE, "", *results.city, ""]
    return lines


CITY_PREAMBLE = [
    "There is no city of real footprints in the shared data: the test city is copies of",
    "`hamburg_2km2` side by side, every other one mirrored so that streets meet at the seams",
    "(`bench/scenarios/mirrored_city.py`). Registration is timed in a fresh process per city;",
    "flights are endpoints of the district's largest free region placed in random copies;",
    "*cold* plans start with an empty window cache, *warm* ones plan the same flight again.",
]
