"""The moving-obstacle section of BENCHMARKS.md: the scenario suite side by side, and targets."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

from bench.common.markdown import num, pct, table, verdict
from bench.common.timing import fraction, median, median_ratio, percentile
from bench.scenarios.moving import KINDS
from bench.suites.moving import METHODS, MovingResults, Outcome

__all__ = ["moving_section", "moving_targets"]

_LABELS = {
    "static": "1. astar_apf static, ignoring movers",
    "snapshot": "2. static-snapshot replanning (discs held where seen)",
    "apf": "3. velocity-aware APF alone, reactive",
    "ours_full": "4a. ours, closed loop, observe full",
    "ours_history": "4b. ours, closed loop, observe history",
}


def _of(results: MovingResults, method: str, maps: Sequence[str] | None = None) -> list[Outcome]:
    return [
        o for o in results.outcomes if o.method == method and (maps is None or o.map_name in maps)
    ]


def _extra(rows: Sequence[Outcome], field: str) -> float:
    reached = [o for o in rows if o.reached]
    ours = [getattr(o, field) for o in reached]
    base = [getattr(o, "static_" + field) for o in reached]
    return median_ratio(ours, base) - 1 if reached else float("nan")


def _steps(rows: Sequence[Outcome], quiet: bool = False, cpu: bool = False) -> list[float]:
    field = ("quiet_step" if quiet else "step") + ("_cpu_ms" if cpu else "_ms")
    return [ms for o in rows for ms in getattr(o, field)]


def _method_rows(results: MovingResults) -> list[list[str]]:
    rows = []
    for method in METHODS:
        found = _of(results, method)
        steps, quiet = _steps(found, cpu=True), _steps(found, quiet=True, cpu=True)
        looped = method in ("snapshot", "ours_full", "ours_history")
        rows.append(
            [
                _LABELS[method],
                str(len(found)),
                pct(fraction([o.collision for o in found])),
                pct(fraction([o.separation_loss for o in found])),
                pct(fraction([o.reached for o in found])),
                pct(_extra(found, "length_m")),
                pct(_extra(found, "arrival_s")),
                num(sum(o.replans for o in found) / max(len(found), 1)) if looped else "-",
                f"{num(median(steps))} / {num(percentile(steps, 99))}" if looped else "-",
                f"{num(median(quiet), 3)} / {num(percentile(quiet, 99), 3)}" if looped else "-",
            ]
        )
    return rows


def _kind_rows(results: MovingResults) -> list[list[str]]:
    rows = []
    for kind in KINDS:
        cells = [kind]
        for method in ("static", "snapshot", "apf", "ours_full", "ours_history"):
            found = [o for o in _of(results, method) if o.kind == kind]
            cells.append(
                f"{sum(o.collision for o in found)} / {sum(o.separation_loss for o in found)} / "
                f"{sum(o.reached for o in found)} of {len(found)}"
            )
        rows.append(cells)
    return rows


def _speed_lines(results: MovingResults) -> list[str]:
    lines = []
    for row in results.speed:
        lines += [
            f"Plan time on `{row.map_name}` (1 m grid), {row.pairs} seeded pairs anywhere in the "
            "largest free region, warm, one after the other on each pair: the static `astar_apf` "
            "plan (`planner.plan`), the time-aware pipeline with no movers "
            "(`planner.timed.pipeline.plan_timed`: SIPP in the static corridor's band, then the "
            "whole "
            "grid, which where no mover can come near is the static corridor search itself; "
            "timed shortcuts; exact metrics), and "
            "`planner.plan(..., moving_obstacles=10 tracks)` with 10 movers crossing the static "
            f"route at 0.5-2 x the UAV's speed ({row.no_safe_plan_10} of them had no safe plan). "
            "Each is the wall time and the CPU (thread) time of the whole call, exact metrics "
            "included.",
            "",
        ]
        plans = [
            ("static astar_apf", row.static_ms, row.static_cpu_ms),
            ("time-aware, 0 movers", row.timed_0_ms, row.timed_0_cpu_ms),
            ("time-aware, 10 movers", row.timed_10_ms, row.timed_10_cpu_ms),
        ]
        lines += table(
            [
                "plan",
                "median ms",
                "p90 ms",
                "CPU median ms",
                "CPU p90 ms",
                "ratio to static (median per pair, wall / CPU)",
            ],
            [
                [
                    name,
                    num(median(wall)),
                    num(percentile(wall, 90)),
                    num(median(cpu)),
                    num(percentile(cpu, 90)),
                    f"{num(median_ratio(wall, row.static_ms))} / "
                    f"{num(median_ratio(cpu, row.static_cpu_ms))}",
                ]
                for name, wall, cpu in plans
            ],
        )
    return lines


def moving_section(results: MovingResults) -> list[str]:
    """The suite's section: how the scenarios were made, the methods side by side, speed."""
    per_map = Counter(o.map_name for o in _of(results, "static"))
    avoidable = sum(o.avoidable for o in _of(results, "static"))
    sim = results.sim
    lines = [
        "## Moving obstacles (issue 6)",
        "",
        f"{results.scenarios} seeded scenarios ("
        + ", ".join(f"{count} on `{name}`" for name, count in per_map.items())
        + "; `generated_*` are 300 m x 300 m maps of 45 random blocks on a 1 m grid), one kind "
        "in turn: " + ", ".join(f"`{k}`" for k in KINDS) + " (see `bench/scenarios/moving.py`). "
        "Each is timed against the static `astar_apf` plan of a seeded start-goal pair "
        "60-300 m apart, so that its movers really meet it; every track starts 5 s before "
        "departure. Movers fly straight in the plane and are not kept out of buildings. "
        f"Closed loops: `dt_s` {sim.dt_s:g}, `horizon_s` {sim.horizon_s:g}, at most "
        f"{sim.max_steps} steps. UAV: radius 0.5 m, safety 0.6 m, 4 m/s, hovering allowed.",
        "",
        "A scenario is *avoidable* when the full-knowledge time-aware planner "
        "(`planner.plan(..., moving_obstacles=true tracks)`) finds a plan: "
        f"{avoidable} of {len(_of(results, 'static'))}. The generator keeps every scenario a "
        "fair test: no mover is parked on the start or the goal (a plan with no turn has its "
        "`junction` mid-way, the mover coming down the street ahead). Collision: closer than "
        "the sum of the "
        "radii; separation loss: closer than the required separation (UAV radius + obstacle "
        "radius + safety distance), both from the exact closest approach of the flown path to "
        "each true track. Extra length and arrival: median over reached scenarios of "
        "method / static - 1. Step latency: the CPU (thread) time of each step's decision "
        "(`FlightMetrics.step_cpu_ms`: observe, predict, check the plan within the horizon, "
        "and any replan tried, successful or not; the wall time, `step_ms`, is in the targets "
        "beside it: on a shared machine its tail is the waits for a core); a quiet step is one "
        "that tried no replan.",
        "",
    ]
    lines += table(
        [
            "method",
            "runs",
            "collision",
            "separation loss",
            "goal reached",
            "extra length",
            "extra arrival",
            "replans / scenario",
            "step CPU ms median / p99",
            "quiet step CPU ms median / p99",
        ],
        _method_rows(results),
    )
    lines += [
        "By scenario kind (collisions / separation losses / reached, of the scenarios):",
        "",
    ]
    lines += table(
        ["kind", "static", "snapshot", "apf", "ours full", "ours history"], _kind_rows(results)
    )
    lines += _speed_lines(results)
    return lines


def moving_targets(results: MovingResults) -> list[list[str]]:
    """Rows of the issue-6 targets: target, bar, measured, verdict."""
    full = [o for o in _of(results, "ours_full") if o.avoidable]
    history = _of(results, "ours_history")
    hamburg = _of(results, "ours_history", ["hamburg_1km2"])
    steps, quiet = _steps(hamburg, cpu=True), _steps(hamburg, quiet=True, cpu=True)
    wall_steps, wall_quiet = _steps(hamburg), _steps(hamburg, quiet=True)
    full_losses = sum(o.separation_loss for o in full)
    collisions = sum(o.collision for o in history)
    loss = fraction([o.separation_loss for o in history])
    reached = fraction([o.reached for o in history])
    extra = _extra(history, "arrival_s")
    rows = [
        [
            "observe full: separation losses where a plan exists",
            "0",
            f"{full_losses} of {len(full)}",
            verdict(full_losses == 0),
        ],
        [
            "observe history: collisions",
            "0",
            f"{collisions} of {len(history)}",
            verdict(collisions == 0),
        ],
        ["observe history: separation loss", "<= 1 %", pct(loss), verdict(loss <= 0.01)],
        ["observe history: goal reached", ">= 99 %", pct(reached), verdict(reached >= 0.99)],
        [
            "observe history: median extra arrival over static",
            "<= 15 %",
            pct(extra),
            verdict(extra <= 0.15),
        ],
        [
            "replanning step on Hamburg 1 km2, p99 (CPU; wall beside)",
            "<= 20 ms",
            f"{num(percentile(steps, 99))} ms (wall {num(percentile(wall_steps, 99))} ms)",
            verdict(percentile(steps, 99) <= 20),
        ],
        [
            "step that needs no replan on Hamburg 1 km2, p99 (CPU; wall beside)",
            "<= 1 ms",
            f"{num(percentile(quiet, 99), 3)} ms (median {num(median(quiet), 3)}; wall p99 "
            f"{num(percentile(wall_quiet, 99), 3)} ms)",
            verdict(percentile(quiet, 99) <= 1),
        ],
    ]
    for row in results.speed:
        ten, ten_cpu = median(row.timed_10_ms), median(row.timed_10_cpu_ms)
        ratio = median_ratio(row.timed_0_ms, row.static_ms)
        ratio_cpu = median_ratio(row.timed_0_cpu_ms, row.static_cpu_ms)
        rows += [
            [
                "time-aware plan, 10 movers, Hamburg 1 km2 at 1 m, median warm (CPU; wall beside)",
                "<= 50 ms",
                f"{num(ten_cpu)} ms (wall {num(ten)} ms)",
                verdict(ten_cpu <= 50),
            ],
            [
                "time-aware plan, 0 movers / static astar_apf (median per pair, CPU; wall beside)",
                "<= 1.2",
                f"{num(ratio_cpu)} (wall {num(ratio)})",
                verdict(ratio_cpu <= 1.2),
            ],
        ]
    return rows
