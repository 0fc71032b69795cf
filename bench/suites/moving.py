"""Moving obstacles (issue 6): the seeded scenario suite and the time-aware planner's speed.

On the Hamburg 1 km2 footprints and on generated maps, each scenario (:mod:`bench.scenarios.moving`)
is flown by five methods side by side:

1. ``static``: the ``astar_apf`` plan flown as is, ignoring the movers;
2. ``snapshot``: the closed loop replanning around each mover as a disc held where it is now
   (the usual approach);
3. ``apf``: the velocity-aware APF alone, reactive, from start to goal;
4. ``ours_full`` and ``ours_history``: the closed loop (:func:`planner.simulate`) with the true
   tracks, and with what has been seen so far.

A scenario is *avoidable* when the full-knowledge time-aware planner finds a plan
(:func:`planner.plan` with the true tracks). The speed part times the time-aware plan with 10
crossing movers and with none against the static ``astar_apf`` plan, pair by pair.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.common.datasets import load_footprints
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.scenarios.moving import KINDS, Scenario, make_scenario
from bench.suites.moving_speed import UAV, SpeedRow, speed_row
from planner import (
    APFConfig,
    DoneEvent,
    NoSafePlanError,
    PlanningError,
    PlanningMap,
    PlanningProblem,
    SimulationConfig,
    TimedPath,
    Track,
    build_map,
    closest_approach,
    plan,
    simulate,
    warm_up,
)
from planner.moving.movers import MoverPack
from planner.timed.apf_moving import apf_among_movers

__all__ = ["METHODS", "MovingResults", "Outcome", "run", "run_scenario"]

METHODS = ("static", "snapshot", "apf", "ours_full", "ours_history")
Log = Callable[[str], None]


@dataclass(frozen=True)
class Outcome:
    """One method on one scenario: what it reached and how close it came."""

    scenario: str
    map_name: str
    kind: str
    method: str
    avoidable: bool
    reached: bool
    collision: bool
    separation_loss: bool
    length_m: float
    arrival_s: float
    static_length_m: float
    static_arrival_s: float
    replans: int
    step_ms: tuple[float, ...] = ()
    quiet_step_ms: tuple[float, ...] = ()
    step_cpu_ms: tuple[float, ...] = ()
    quiet_step_cpu_ms: tuple[float, ...] = ()


@dataclass
class MovingResults:
    """Every outcome, the plan-time rows, and how the scenarios were drawn."""

    outcomes: list[Outcome] = field(default_factory=list)
    speed: list[SpeedRow] = field(default_factory=list)
    scenarios: int = 0
    maps: list[str] = field(default_factory=list)
    sim: SimulationConfig = SimulationConfig()


def _judge(path: TimedPath, tracks: Sequence[Track]) -> tuple[bool, bool]:
    """Collision (below the sum of radii) and separation loss (below the required), exact."""
    collision = loss = False
    for track in tracks:
        distance, _ = closest_approach(path, track)
        collision |= distance < UAV.radius_m + track.radius_m
        loss |= distance < UAV.required_clearance_m + track.radius_m - 1e-6
    return collision, loss


def _flown(city: PlanningMap, scenario: Scenario, observe: str, sim: SimulationConfig):
    """The closed loop's done event, its steps' decision times and those without a replan.

    Times are wall and CPU (thread time): (done, steps, quiet, CPU steps, CPU quiet).
    """
    problem = PlanningProblem(city, scenario.start, scenario.goal, UAV)
    loop = simulate(
        problem,
        scenario.tracks,
        SimulationConfig(
            dt_s=sim.dt_s,
            horizon_s=sim.horizon_s,
            observe=observe,
            max_steps=sim.max_steps,
            progress_every=0,
        ),
    )
    done = [event for event in loop if isinstance(event, DoneEvent)][0]
    steps, cpu = list(done.metrics.step_ms), list(done.metrics.step_cpu_ms)
    quiet = [ms for ms, tried in zip(steps, done.metrics.replanned, strict=True) if not tried]
    quiet_cpu = [ms for ms, tried in zip(cpu, done.metrics.replanned, strict=True) if not tried]
    return done, steps, quiet, cpu, quiet_cpu


def run_scenario(
    city: PlanningMap, scenario: Scenario, sim: SimulationConfig, avoidable: bool
) -> list[Outcome]:
    """Every method on one scenario."""
    static = scenario.static
    base = dict(
        scenario=scenario.id,
        map_name=scenario.map_name,
        kind=scenario.kind,
        avoidable=avoidable,
        static_length_m=static.metrics.length_m,
        static_arrival_s=float(static.times_s[-1]),
    )
    collision, loss = _judge(static.path, scenario.tracks)
    outcomes = [
        Outcome(
            method="static",
            reached=True,
            collision=collision,
            separation_loss=loss,
            length_m=static.metrics.length_m,
            arrival_s=float(static.times_s[-1]),
            replans=0,
            **base,
        )
    ]
    required = UAV.required_clearance_m
    budget = int(3 * static.metrics.length_m / APFConfig().step_m) + 200
    problem = PlanningProblem(city, scenario.start, scenario.goal, UAV)  # the default gains
    run = apf_among_movers(problem, MoverPack.of(scenario.tracks, required), 0.0, budget)
    collision, loss = _judge(run.path, scenario.tracks)
    reached = run.status.value == "reached"
    length = float(np.hypot(*np.diff(run.path.points, axis=0).T).sum())
    outcomes.append(
        Outcome(
            method="apf",
            reached=reached,
            collision=collision,
            separation_loss=loss,
            length_m=length,
            arrival_s=run.path.end_s,
            replans=0,
            **base,
        )
    )
    for method, observe in (
        ("snapshot", "snapshot"),
        ("ours_full", "full"),
        ("ours_history", "history"),
    ):
        done, steps, quiet, cpu, quiet_cpu = _flown(city, scenario, observe, sim)
        collision, loss = (False, False)
        if len(done.path.times_s) > 1:
            collision = done.metrics.collisions > 0
            loss = done.metrics.separation_losses > 0
        outcomes.append(
            Outcome(
                method=method,
                reached=done.status == "reached",
                collision=collision,
                separation_loss=loss,
                length_m=done.metrics.length_m,
                arrival_s=done.metrics.arrival_s or float("nan"),
                replans=done.metrics.replans,
                step_ms=tuple(steps),
                quiet_step_ms=tuple(quiet),
                step_cpu_ms=tuple(cpu),
                quiet_step_cpu_ms=tuple(quiet_cpu),
                **base,
            )
        )
    return outcomes


def _avoidable(city: PlanningMap, scenario: Scenario) -> bool:
    try:
        plan(city, scenario.start, scenario.goal, uav=UAV, moving_obstacles=scenario.tracks)
    except NoSafePlanError:
        return False
    return True


def _scenarios(city, map_name, count, seed, *, min_m, max_m) -> list[Scenario]:
    rng = np.random.default_rng(seed)
    pairs = sample_pairs(
        city, 20 * count, seed, required_m=UAV.required_clearance_m, open_space=False
    )
    found = []
    for start, goal in pairs:
        if len(found) == count:
            break
        if not min_m <= float(np.hypot(goal[0] - start[0], goal[1] - start[1])) <= max_m:
            continue
        try:
            static = plan(city, start, goal, uav=UAV)
        except PlanningError:
            continue
        kind = KINDS[len(found) % len(KINDS)]
        found.append(make_scenario(rng, len(found), map_name, kind, static, UAV.speed_mps))
    return found


def generated_map(seed: int, size_m: float = 300.0, blocks: int = 45) -> PlanningMap:
    """A seeded map of rectangular blocks (streets between them), on a 1 m grid."""
    rng = np.random.default_rng(seed)
    polygons = []
    for _ in range(blocks):
        x, y = rng.uniform(10, size_m - 40, 2)
        w, h = rng.uniform(8, 30, 2)
        polygons.append([(x, y), (x + w, y), (x + w, y + h), (x, y + h)])
    return build_map(polygons, bounds=(0, 0, size_m, size_m), resolution=1.0)


def run(
    root: Path, *, quick: bool = False, seed: int = 11, log: Log = lambda m: None
) -> MovingResults:  # noqa: E501
    """The scenario suite and the plan-time measurements."""
    warm_up()
    sim = SimulationConfig()
    results = MovingResults(sim=sim)
    footprints = load_footprints(root)
    hamburg = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    maps = [("hamburg_1km2", hamburg, (60.0, 300.0))]
    maps += [(f"generated_{k}", generated_map(seed + k), (60.0, 250.0)) for k in range(2)]
    per_map = {
        "hamburg_1km2": 6 if quick else 108,
        "generated_0": 3 if quick else 54,
        "generated_1": 3 if quick else 54,
    }
    for name, city, (low, high) in maps:
        results.maps.append(name)
        scenarios = _scenarios(city, name, per_map[name], seed, min_m=low, max_m=high)
        log(f"moving: {len(scenarios)} scenarios on {name}")
        for i, scenario in enumerate(scenarios):
            avoidable = _avoidable(city, scenario)
            results.outcomes += run_scenario(city, scenario, sim, avoidable)
            results.scenarios += 1
            if i % 20 == 19:
                log(f"moving: {name} {i + 1}/{len(scenarios)}")
    results.speed.append(speed_row(hamburg, "hamburg_1km2", 5 if quick else 30, seed))
    log("moving: plan times done")
    return results
