"""The fleet suite's part of BENCHMARKS.md: the issue-10 targets, and the fleet and race tables."""

from __future__ import annotations

from bench.common.markdown import num, table, verdict
from bench.suites.fleet import FleetSuiteResults

__all__ = ["fleet_section", "fleet_targets"]


def fleet_targets(results: FleetSuiteResults) -> list[list[str]]:
    """Rows of the targets table: bar, measured figure, verdict."""
    fleet = results.fleet
    rows = [
        [
            f"{fleet.missions} crossing missions on {fleet.dataset}: conflicts in the fleet answer "
            "(checked exactly by the benchmark)",
            "0",
            f"{fleet.fleet_conflicts} (solo plans: {fleet.solo_conflicts})",
            verdict(fleet.fleet_conflicts == 0),
        ]
    ]
    race = results.race
    if race is None:
        rows.append(
            [
                "Two replicas, one redis-server",
                "0 lost, 0 conflicts",
                f"not measured: {results.race_skipped}",
                "n/a",
            ]
        )
        return rows
    rows.append(
        [
            f"Two replicas, one redis-server: {race.intents} pairwise-conflicting intents at once",
            "0 lost, 0 accepted conflicts",
            f"{race.lost} lost, {race.accepted_conflicts} conflicts ({race.accepted} accepted, "
            f"{race.refused} refused, {race.errors} errors)",
            verdict(race.lost == 0 and race.accepted_conflicts == 0 and race.errors == 0),
        ]
    )
    rows.append(
        [
            "A map registered on one replica, first request on the other",
            "200",
            f"{race.first_request_status} ({num(race.first_request_ms, 0)} ms, map built there)",
            verdict(race.first_request_status == 200),
        ]
    )
    return rows


def _levels_rows(results: FleetSuiteResults) -> list[list[str]]:
    """The same fleet in 3D, levels 15 m apart: how many took a level, and the delays then."""
    levels = results.levels
    if levels is None:
        return []
    moved = levels.methods.get("level", 0)
    others = ", ".join(f"{name} {count}" for name, count in sorted(levels.methods.items()))
    return [
        [
            "in 3D, levels 15 m apart (20-120 m, bands +- 5 m, 5 m between): took a level "
            "instead of a delay; delay median / max then",
            f"{moved} ({others}; {levels.fleet_conflicts} conflicts); "
            f"{num(levels.delay_s[0])} / {num(levels.delay_s[1])} s",
        ]
    ]


def fleet_section(results: FleetSuiteResults) -> list[str]:
    """The fleet section: how it was made, the fleet table and the race table."""
    fleet = results.fleet
    methods = ", ".join(f"{name} {count}" for name, count in sorted(fleet.methods.items()))
    lines = [
        "## Fleets and shared state (issue 10)",
        "",
        "```",
        "python -m bench.run --only fleet",
        "```",
        "",
        f"{fleet.missions} missions on {fleet.dataset} (seed {fleet.seed}) between eight depots on "
        "a ring around the map's centre (endpoints at least 5 m apart), departures drawn within "
        "60 s, default UAV (radius 0.5 m, safety 0.6 m, 4 m/s), `astar_apf`. Each is planned "
        "alone (the solo plans, by the benchmark itself) and the fleet by "
        "`planner.fleet.prioritized.plan_fleet` (priority order, each around the accepted plans "
        "before it; "
        "a plan occupies the airspace from departure to arrival plus a 30 s hold at its goal). "
        "Conflicts are counted by the benchmark with the exact closest approach of the "
        "piecewise-linear motions (both radii plus the larger safety distance).",
        "",
    ]
    lines += table(
        ["figure", "value"],
        [
            ["missions planned / failed", f"{fleet.planned} / {fleet.failed}"],
            ["conflicting pairs among the solo plans", str(fleet.solo_conflicts)],
            ["conflicting pairs among the fleet's plans", str(fleet.fleet_conflicts)],
            ["how each mission was planned", methods],
            ["fleet planning time, total (wall)", f"{num(fleet.total_s, 1)} s"],
            ["planner time per mission, median", f"{num(fleet.per_mission_ms, 0)} ms"],
            ["solo plans' planner time, total", f"{num(fleet.solo_total_s, 1)} s"],
            [
                "delay over the solo plan, median / max",
                f"{num(fleet.delay_s[0])} / {num(fleet.delay_s[1])} s",
            ],
            [
                "extra length over the solo plan, median / max",
                f"{num(fleet.extra_length_m[0])} / {num(fleet.extra_length_m[1])} m",
            ],
            [
                "the same, median over the missions that did not keep their solo plan",
                f"{num(fleet.moved_delay_s)} s, {num(fleet.moved_extra_length_m)} m",
            ],
            ["makespan (first departure to last arrival)", f"{num(fleet.makespan_s, 1)} s"],
            *_levels_rows(results),
        ],
    )
    race = results.race
    if race is None:
        return lines + [f"Two-replica race not run: {results.race_skipped}.", ""]
    lines += [
        "Two uvicorn replicas on one throwaway redis-server (loopback): a map registered on the "
        f"first is planned on the second at its first request; then {race.intents} intents that "
        "all cross the centre of a 200 m map at the same instant are posted at once, alternately "
        "to the two replicas. Lost = accepted (201) but missing from a replica's list.",
        "",
    ]
    lines += table(
        ["figure", "value"],
        [
            [
                "first request on the other replica",
                f"{race.first_request_status}, {num(race.first_request_ms, 0)} ms",
            ],
            [
                "intents accepted / refused (409) / errors",
                f"{race.accepted} / {race.refused} / {race.errors}",
            ],
            ["accepted intents lost", str(race.lost)],
            ["conflicting pairs among the accepted", str(race.accepted_conflicts)],
        ],
    )
    return lines
