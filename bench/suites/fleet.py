"""Fleets on Hamburg, and two replicas racing for one airspace.

- **Fleet.** Crossing missions on the Hamburg 1 km2 map (seeded, between eight depots on a
  ring around the centre, so that routes share and cross corridors), departures within 60 s, are
  planned alone (the *solo* plans) and as a fleet with :func:`planner.fleet.prioritized.plan_fleet`.
  The benchmark checks both sets itself, exactly (closest approach of the piecewise-linear
  motions while both are in the airspace, against both radii plus the larger safety distance):
  conflicting pairs among the solo plans, and among the fleet's plans (the target is 0). It
  reports the fleet's planning time (total, and the median per mission), each mission's delay
  and extra length over its solo plan, and how the conflicting missions were resolved. The
  same fleet is planned again in 3D with levels 15 m apart (each mission at 30 m in the default
  envelope, 20-120 m, its band +- 5 m, 5 m between bands): how many took a level, the delays.
- **Replicas.** Two uvicorn replicas on one throwaway redis-server (loopback), racing for one
  airspace (:mod:`bench.suites.replica_race`). Skipped with a note without redis-server.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from bench.common.datasets import load_footprints
from bench.common.redis_server import redis_available, start_redis
from bench.common.service_process import start_server
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.replica_race import RaceRow, race_intents
from planner import (
    AltitudeConfig,
    FleetConfig,
    FleetProblem,
    Mission,
    Motion,
    PlanningError,
    UAVConfig,
    build_map,
    conflicting_pairs,
    motion_of_plan,
    plan,
    plan_fleet,
    warm_up,
)

__all__ = [
    "FleetRow",
    "FleetSuiteResults",
    "crossing_missions",
    "run",
    "run_fleet",
]

Log = Callable[[str], None]
LEVELS = FleetConfig(level_step_m=15.0, height_uncertainty_m=5.0)
"""The fleet in 3D: the service's defaults with SKYROUTE_FLEET_LEVEL_STEP_M=15."""
DEPARTURE_WINDOW_S = 60.0
DEPOTS = 8
DEPOT_RADIUS_M = 25.0
ENDPOINT_SPACING_M = 5.0


@dataclass(frozen=True)
class FleetRow:
    """One fleet plan and the benchmark's own exact checks of it."""

    dataset: str
    missions: int
    planned: int
    failed: int
    solo_conflicts: int  # recomputed here from the solo plans
    fleet_conflicts: int  # recomputed here from the returned plans
    methods: dict[str, int]
    total_s: float
    per_mission_ms: float  # median planner time per mission: solo plan, plus a time-aware replan
    solo_total_s: float  # the planner's time of the solo plans of the planned missions
    delay_s: tuple[float, float]  # median, max over planned missions
    extra_length_m: tuple[float, float]
    moved_delay_s: float  # median over the missions that did not keep their solo plan
    moved_extra_length_m: float
    makespan_s: float
    seed: int


@dataclass(frozen=True)
class FleetSuiteResults:
    """What the fleet suite measured, and why a part was skipped (None if it ran)."""

    fleet: FleetRow
    race: RaceRow | None
    race_skipped: str | None
    levels: FleetRow | None = None  # the same fleet in 3D, with levels (:data:`LEVELS`)


def crossing_missions(city: Any, count: int, seed: int, uav: UAVConfig) -> list[Mission]:
    """Seeded missions between depots on a ring around the map's centre, crossing its middle.

    Eight depots sit on a circle of 0.4 times the map's width (each moved to the nearest free
    point; a depot with too little free space around it is left out); each mission flies from one
    depot to another (never its own), starting and ending at free points within
    ``DEPOT_RADIUS_M`` of them (no two endpoints closer than ``ENDPOINT_SPACING_M``), so
    routes share and cross corridors, head-on too.
    """
    bounds = city.world.bounds
    centre = np.array([(bounds.min_x + bounds.max_x) / 2, (bounds.min_y + bounds.max_y) / 2])
    ring = 0.4 * min(bounds.width_m, bounds.height_m)
    angles = np.arange(DEPOTS) * 2 * math.pi / DEPOTS
    depots = centre + ring * np.column_stack([np.cos(angles), np.sin(angles)])
    pairs = sample_pairs(city, 40_000, seed, required_m=uav.required_clearance_m, open_space=False)
    pool = np.array([p for pair in pairs for p in pair])
    depots = np.array([pool[np.argmin(np.hypot(*(pool - depot).T))] for depot in depots])
    near = [pool[np.hypot(*(pool - depot).T) <= DEPOT_RADIUS_M] for depot in depots]
    usable = [k for k, points in enumerate(near) if len(points) >= 4 * count / DEPOTS]
    rng = np.random.default_rng(seed)
    departures = np.sort(rng.uniform(0.0, DEPARTURE_WINDOW_S, count))
    taken: list[list[np.ndarray]] = [[] for _ in depots]
    missions = []
    for k in range(count):
        a, b = rng.choice(usable, size=2, replace=False)
        start, goal = _spaced(near[a], taken[a], rng), _spaced(near[b], taken[b], rng)
        missions.append(
            Mission(
                f"m{k:02d}",
                (float(start[0]), float(start[1])),
                (float(goal[0]), float(goal[1])),
                float(departures[k]),
                0,
                uav,
            )
        )
    return missions


def _spaced(points: np.ndarray, taken: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """A point of ``points`` at least ``ENDPOINT_SPACING_M`` from every one already taken.

    Two UAVs cannot share a landing spot: a plan holds at its goal after arrival.
    """
    order = rng.permutation(len(points))
    for index in order:  # bounded by the points near the depot
        point = points[index]
        if all(math.dist(point, other) >= ENDPOINT_SPACING_M for other in taken):
            taken.append(point)
            return point
    raise RuntimeError("a depot ran out of spaced endpoints: fewer missions, or a wider depot")


def _median_max(values: list[float]) -> tuple[float, float]:
    if not values:
        return math.nan, math.nan
    return float(statistics.median(values)), float(max(values))


def _solo_motions(city: Any, missions: list[Mission], fleet: FleetConfig) -> list[Motion]:
    """Each mission planned alone (no other UAV), as a motion: the benchmark's own baseline."""
    motions = []
    for mission in missions:
        try:
            flat = replace(mission.uav, altitude=None)  # a fleet's plans are flat
            result = plan(city, mission.start, mission.goal, algorithm=fleet.algorithm, uav=flat)
        except PlanningError:
            continue
        uav = mission.uav
        motions.append(
            motion_of_plan(
                mission.id,
                result,
                mission.departure_s,
                uav.radius_m,
                uav.safety_distance_m,
                fleet.hold_s,
            )
        )
    return motions


def run_fleet(
    city: Any, missions: list[Mission], dataset: str, seed: int, fleet: FleetConfig
) -> FleetRow:
    """Plan the fleet, then check its plans and the solo plans exactly, here."""
    started = time.perf_counter()
    result = plan_fleet(FleetProblem(city, tuple(missions), fleet=fleet))
    total_s = time.perf_counter() - started
    plans = result.plans
    solo = _solo_motions(city, missions, fleet)
    accepted = [p.motion for p in plans]
    moved = [p for p in plans if p.method != "solo"]
    methods: dict[str, int] = {}
    for p in plans:
        methods[p.method] = methods.get(p.method, 0) + 1
    per_mission = [
        p.solo.metrics.planning_ms
        + (p.result.metrics.planning_ms if p.method == "time_aware" else 0.0)
        for p in plans
    ]
    return FleetRow(
        dataset=dataset,
        missions=len(missions),
        planned=len(plans),
        failed=len(missions) - len(plans),
        solo_conflicts=len(conflicting_pairs(solo)),
        fleet_conflicts=len(conflicting_pairs(accepted, fleet.separation)),
        methods=methods,
        total_s=total_s,
        per_mission_ms=float(statistics.median(per_mission)) if per_mission else math.nan,
        solo_total_s=sum(p.solo.metrics.planning_ms for p in plans) / 1e3,
        delay_s=_median_max([p.delay_s for p in plans]),
        extra_length_m=_median_max([p.extra_length_m for p in plans]),
        moved_delay_s=_median_max([p.delay_s for p in moved])[0],
        moved_extra_length_m=_median_max([p.extra_length_m for p in moved])[0],
        makespan_s=result.makespan_s,
        seed=seed,
    )


def run(root: Path, *, quick: bool = False, log: Log = lambda _: None) -> FleetSuiteResults:
    """The fleet on Hamburg 1 km2, then the two-replica race (when redis-server is here)."""
    warm_up()
    footprints = load_footprints(root, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    seed = 11
    uav = UAVConfig()
    missions = crossing_missions(city, 12 if quick else 50, seed, uav)
    log(f"fleet: {len(missions)} crossing missions on hamburg_1km2")
    fleet = run_fleet(city, missions, "hamburg_1km2", seed, FleetConfig())
    log(f"fleet: planned in {fleet.total_s:.1f} s, {fleet.fleet_conflicts} conflicts")
    in_levels = [replace(m, uav=replace(uav, altitude=AltitudeConfig())) for m in missions]
    levels = run_fleet(city, in_levels, "hamburg_1km2", seed, LEVELS)
    log(f"fleet in 3D: {levels.methods.get('level', 0)} missions took another level")
    missing = redis_available()
    if missing is not None:
        return FleetSuiteResults(fleet, None, missing, levels)
    with start_redis() as url:
        env = {"SKYROUTE_REDIS_URL": url}
        with start_server(1, env) as first, start_server(1, env) as second:
            race = race_intents(first, second)
    log(f"race: {race.accepted} of {race.intents} accepted, {race.lost} lost")
    return FleetSuiteResults(fleet, race, None, levels)
