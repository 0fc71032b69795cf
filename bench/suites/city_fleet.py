"""A fleet across a city: 200 missions from eight depots to customers 1-6 km away.

::

    python -m bench.suites.city_fleet                # 200 missions on the 8.6 km city
    python -m bench.suites.city_fleet --quick        # 20 missions on a 4 km city
    python -m bench.suites.city_fleet --profile 25   # and the 25 costliest functions

The city is the mirrored Hamburg city of :mod:`bench.suites.city` (copies of hamburg_2km2);
the missions are :func:`bench.scenarios.city_missions.depot_missions`. The fleet is planned by
:func:`planner.plan_fleet` on the city (:class:`planner.CityFleetMap`) with a cold window
cache, then again with ground delays only (``time_aware=False``, the windows the first left).
The benchmark checks the plans itself, exactly, as :mod:`bench.suites.fleet` does: each
accepted plan and each solo plan made into a motion here (:func:`planner.motion_of_plan`,
the fleet's hold at the goal) and every pair's closest approach (:func:`planner.
conflicting_pairs`); and for each mission delayed on the ground, whether one window would
have held its route (:func:`planner.window_for`), the map its time-aware plan needs. Prints
Markdown.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bench.common.datasets import load_footprints, needed_data_root
from bench.common.markdown import num, pct, table
from bench.common.timing import median
from bench.scenarios.city_missions import depot_missions
from bench.scenarios.mirrored_city import mirrored_city
from bench.suites.city import DISTRICT, _district_points
from planner import (
    CityFleetMap,
    CityMap,
    Deadline,
    FleetConfig,
    FleetProblem,
    MissionFailure,
    MissionPlan,
    SubmapCache,
    UAVConfig,
    build_city,
    conflicting_pairs,
    motion_of_plan,
    plan_fleet,
    warm_up,
    window_for,
)

__all__ = ["FleetRun", "main", "run_fleet"]

SEED = 18
LONG_DELAY_S = 60.0


@dataclass(frozen=True)
class FleetRun:
    """One fleet plan on the city and the benchmark's own checks of it."""

    label: str
    missions: int
    planned: int
    wall_s: float
    solo_s: float  # the planner's time of the planned missions' solo plans
    solo_conflicts: int  # pairs among the solo plans (checked here)
    conflicts: int  # pairs among the accepted plans (checked here)
    methods: dict[str, int]
    long_delays: int  # ground delays over LONG_DELAY_S
    delay_s: tuple[float, float]  # median, max
    no_window: int  # missions delayed on the ground whose route no one window holds
    window_builds: int
    failures: dict[str, int]  # the failed missions by error


def _motions(plans: list[MissionPlan], solo: bool):  # type: ignore[no-untyped-def]
    hold = FleetConfig().hold_s
    return [
        motion_of_plan(
            p.mission.id,
            p.solo if solo else p.result,
            p.mission.departure_s,
            p.mission.uav.radius_m,
            p.mission.uav.safety_distance_m,
            hold,
        )
        for p in plans
    ]


def run_fleet(city: CityMap, missions, label: str, fleet: FleetConfig) -> FleetRun:  # type: ignore[no-untyped-def]
    """Plan the fleet on ``city`` (its window cache as it is), then check it here."""
    builds = city.windows.builds
    started = time.perf_counter()
    result = plan_fleet(FleetProblem(CityFleetMap(city), tuple(missions), fleet=fleet))
    wall_s = time.perf_counter() - started
    built = city.windows.builds - builds
    plans = result.plans
    delays = [p.delay_s for p in plans]
    grounded = [p for p in plans if p.method == "ground_delay"]
    never = Deadline.never()
    return FleetRun(
        label=label,
        missions=len(missions),
        planned=len(plans),
        wall_s=wall_s,
        solo_s=sum(p.solo.metrics.planning_ms for p in plans) / 1e3,
        solo_conflicts=len(conflicting_pairs(_motions(plans, solo=True))),
        conflicts=len(conflicting_pairs(_motions(plans, solo=False), fleet.separation)),
        methods=dict(Counter(p.method for p in plans)),
        long_delays=sum(p.method == "ground_delay" and p.delay_s > LONG_DELAY_S for p in plans),
        delay_s=(median(delays), max(delays, default=float("nan"))),
        no_window=sum(
            window_for(city, [(p.mission.start, p.mission.goal)], never) is None for p in grounded
        ),
        window_builds=built,
        failures=dict(
            Counter(
                type(o.error).__name__ for o in result.outcomes if isinstance(o, MissionFailure)
            )
        ),
    )


def _row(run: FleetRun) -> list[str]:
    methods = ", ".join(f"{k} {v}" for k, v in sorted(run.methods.items()))
    return [
        run.label,
        f"{run.planned} / {run.missions}",
        ", ".join(f"{k} {v}" for k, v in sorted(run.failures.items())) or "-",
        num(run.wall_s, 1),
        num(run.solo_s, 1),
        str(run.solo_conflicts),
        str(run.conflicts),
        methods,
        str(run.no_window),
        pct(1 - run.long_delays / max(run.planned, 1)),
        f"{num(run.delay_s[0])} / {num(run.delay_s[1])}",
        str(run.window_builds),
    ]


def measure(root: Path, side_km: float, count: int, profile: int = 0) -> list[str]:
    district = load_footprints(root, DISTRICT)
    city = mirrored_city(district, side_km)
    built = build_city(city.obstacles, bounds=city.bounds)
    free = np.array(_district_points(district, 40_000))
    missions = depot_missions(city, free, count, SEED, UAVConfig())
    warm_up()
    straight = [float(np.hypot(*np.subtract(m.goal, m.start))) for m in missions]
    cold = replace(built, windows=SubmapCache(built.config.cache_bytes))
    profiler = cProfile.Profile() if profile else None
    if profiler is not None:
        profiler.enable()
    runs = [run_fleet(cold, missions, "prioritized", FleetConfig())]
    if profiler is not None:
        profiler.disable()
    runs.append(run_fleet(cold, missions, "ground delays only", FleetConfig(time_aware=False)))
    headers = [
        "fleet",
        "planned",
        "failed by error",
        "wall s",
        "solo plans s",
        "solo conflicting pairs",
        "fleet conflicting pairs",
        "step taken",
        "delayed: no one window",
        "no ground delay over 60 s",
        "delay median / max s",
        "windows built",
    ]
    lines = [
        f"City of {city.area_km2:.0f} km2, {len(city.obstacles):,} buildings; {count} missions "
        f"from {len({m.id.split('-')[0] for m in missions})} depots, straight "
        f"{min(straight) / 1e3:.1f}-{max(straight) / 1e3:.1f} km "
        f"(median {median(straight) / 1e3:.1f}):",
        "",
        *table(headers, [_row(r) for r in runs]),
    ]
    if profiler is not None:
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("cumulative").print_stats(profile)
        lines += ["```", out.getvalue(), "```"]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 4 km city, 20 missions")
    parser.add_argument("--profile", type=int, default=0, help="print the N costliest calls")
    args = parser.parse_args(argv)
    root = needed_data_root()
    side, count = (4.0, 20) if args.quick else (8.0, 200)
    print("\n".join(measure(root, side, count, args.profile)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
