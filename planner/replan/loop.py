"""The closed loop: fly a plan while obstacles move, observe, predict, and replan when needed.

:func:`simulate` flies the current plan in steps of ``dt_s``. At each step the vehicle observes
the obstacles (``"history"``: what it has seen up to now, predicted at constant velocity from
the last two observations; ``"full"``: the true tracks; ``"snapshot"``, a baseline: each
obstacle as a disc held where it is now, the usual approach), checks the rest of its plan within
``horizon_s`` for a predicted loss of separation (exact), and if there is one replans (an APF
detour first, else a fresh time-aware plan; :mod:`planner.replan.step`). It yields typed
events, checks ``problem.deadline`` every step, and ends with a :class:`DoneEvent` whose
status is ``reached``, ``no_safe_plan``, ``timeout`` (the step limit) or ``inside_zone`` (a
zone published during the flight, :mod:`planner.replan.published`, holds where the vehicle
is). With no safe first plan a vehicle that can hover waits at its start and tries again
each step, unless the goal lies beyond the time-aware horizon (a wait does not bring it
nearer). The same input gives the same events. :class:`planner.replan.session.ReplanSession`
is the same decision for a live session fed with observations as they come.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from planner.core.errors import BeyondHorizonError, NoSafePlanError
from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult
from planner.core.vehicle import AltitudeConfig
from planner.geometry.metrics import path_length
from planner.moving.movers import MoverPack
from planner.moving.separation import separations
from planner.moving.tracks import Track
from planner.problem.problem import PlanningProblem
from planner.replan.events import (
    DoneEvent,
    Event,
    FlightMetrics,
    PlanEvent,
    ProgressEvent,
    ReplanEvent,
    SimulationConfig,
)
from planner.replan.levels import LevelReplanner, conflict_ahead, flown_level, heights_at, reach
from planner.replan.published import InsideZoneError, ZoneFeed, publish_each, zone_reason
from planner.replan.replanner import GridReplanner, Replanner
from planner.replan.step import Conflict, ReplanReason, Situation, find_conflict

__all__ = ["simulate"]


def _observed(
    tracks: Sequence[Track], now_s: float, observe: str, margin_m: float = 0.0
) -> tuple[Track, ...]:
    if observe == "full":
        return tuple(tracks)
    if observe == "snapshot":
        return tuple(
            Track.from_samples(
                t.id,
                t.radius_m,
                [(now_s, tuple(t.position_at(now_s)))],
                z_min_m=t.z_min_m,
                z_max_m=t.z_max_m,
            )
            for t in tracks
        )
    seen = (track.observed_until(now_s) for track in tracks)
    return tuple(replace(t, radius_m=t.radius_m + margin_m) if margin_m else t for t in seen)


@dataclass
class _Flight:
    """The flown path so far (times, points, heights: NaN flat), growing as it steps; replans."""

    times: list[float] = field(default_factory=list)
    points: list[np.ndarray] = field(default_factory=list)
    heights: list[float] = field(default_factory=lambda: [0.0])
    replans: int = 0
    step_ms: list[float] = field(default_factory=list)
    replanned: list[bool] = field(default_factory=list)
    step_cpu_ms: list[float] = field(default_factory=list)

    def timed(self, began: tuple[float, float], replanned: bool) -> None:
        """Record one step's decision time since ``began`` (perf counter, thread time)."""
        self.step_ms.append((time.perf_counter() - began[0]) * 1e3)
        self.step_cpu_ms.append((time.thread_time() - began[1]) * 1e3)
        self.replanned.append(replanned)

    def hold(self, until_s: float) -> np.ndarray:
        """Hover where it is until ``until_s``; returns the position."""
        if until_s > self.times[-1]:
            self.times.append(until_s)
            self.points.append(self.points[-1])
            self.heights.append(self.heights[-1])
        return self.points[-1]

    def fly(self, plan: PlanResult, until_s: float) -> np.ndarray:
        """Follow ``plan`` from the last time to ``until_s``; returns the position there."""
        cut = plan.path.between(self.times[-1], until_s)
        self.times += [float(t) for t in cut.times_s[1:]]
        self.points += list(cut.points[1:])
        flat = [math.nan] * (len(cut.times_s) - 1)
        self.heights += flat if plan.level is None else heights_at(plan, cut.times_s[1:]).tolist()
        return cut.points[-1]

    def path(self) -> TimedPath:
        """The path flown so far."""
        return TimedPath(np.array(self.points), np.array(self.times))


def _done(
    problem: PlanningProblem,
    replanner: Replanner,
    flight: _Flight,
    tracks: Sequence[Track],
    status: str,
    steps: int,
    detail: str = "",
) -> DoneEvent:
    path = flight.path()
    radius, required = problem.uav.radius_m, problem.uav.required_clearance_m
    level = None
    if isinstance(replanner, LevelReplanner):
        found, clearance_m, level = flown_level(problem, path, np.array(flight.heights), tracks)
    else:
        found = separations(path, tracks)
        clearance_m = replanner.flown_clearance_m(problem, path.points)
    by_id = {track.id: track for track in tracks}
    collisions = sum(s.distance_m < radius + by_id[s.obstacle_id].radius_m for s in found)
    losses = sum(s.distance_m < required + by_id[s.obstacle_id].radius_m - 1e-6 for s in found)
    metrics = FlightMetrics(
        length_m=path_length(path.points),
        min_clearance_m=clearance_m,
        min_separation_m=min((s.distance_m for s in found), default=math.inf),
        separations=found,
        replans=flight.replans,
        arrival_s=path.end_s if status == "reached" else None,
        collisions=int(collisions),
        separation_losses=int(losses),
        steps=steps,
        step_ms=tuple(flight.step_ms),
        replanned=tuple(flight.replanned),
        step_cpu_ms=tuple(flight.step_cpu_ms),
    )
    return DoneEvent(status, path, metrics, detail, level)


def _fix(
    replanner: Replanner,
    problem: PlanningProblem,
    plan: PlanResult | None,
    conflict: Conflict | None,
    situation: Situation,
    sim: SimulationConfig,
) -> tuple[PlanResult, ReplanReason]:
    """Fix the conflict around the predictions; where their margin leaves no plan, without it."""
    try:
        return replanner.fix(problem, plan, conflict, situation)
    except BeyondHorizonError:
        raise  # too far in time: narrower movers do not bring the goal nearer
    except NoSafePlanError:
        if not (sim.observe == "history" and sim.prediction_margin_m > 0):
            raise
    margin = sim.prediction_margin_m
    bare = tuple(replace(t, radius_m=t.radius_m - margin) for t in situation.movers.tracks)
    unwidened = MoverPack.of(bare, problem.required_clearance_m)
    return replanner.fix(problem, plan, conflict, replace(situation, movers=unwidened))


@dataclass
class _Predictions:
    """What the vehicle predicts of the obstacles, remade only when an observation changes it.

    Under ``"history"`` a track's prediction from now on is the line through its last sample
    before now: it changes only when the vehicle passes one of the true track's sample times
    (``keys``: how many lie before now, per track). Under ``"full"`` it never changes; a
    ``"snapshot"`` changes every step. ``checked_until_s`` is how far the current plan has been
    checked against these predictions, so a step where nothing changed checks only the new
    stretch of its horizon.
    """

    keys: tuple[int, ...] | None = None
    pack: MoverPack | None = None
    checked_until_s: float = -math.inf

    def observe(
        self, tracks: Sequence[Track], now_s: float, sim: SimulationConfig, required_m: float
    ) -> None:
        """Bring the predictions to ``now_s``; forget what was checked if they changed."""
        keys: tuple[int, ...] | None
        if sim.observe == "history":
            keys = tuple(int(np.searchsorted(t.times_s, now_s, side="left")) for t in tracks)
        else:
            keys = (-1,) if sim.observe == "full" else None
        if keys is not None and keys == self.keys and self.pack is not None:
            return
        self.keys = keys
        seen = _observed(tracks, now_s, sim.observe, sim.prediction_margin_m)
        self.pack = MoverPack.of(seen, required_m)
        self.checked_until_s = -math.inf

    def conflict(
        self, plan: PlanResult, now_s: float, horizon_s: float, altitude: AltitudeConfig | None
    ) -> Conflict | None:
        """The predicted conflict on the plan's horizon not yet checked, if any."""
        assert self.pack is not None
        since = max(now_s, self.checked_until_s)
        end = now_s + horizon_s
        if plan.level is None:  # flat: in plan view
            found = find_conflict(plan.path, self.pack, since, end - since)
        else:
            found = conflict_ahead(plan, self.pack, (since, end), altitude)
        self.checked_until_s = since if found is not None else end
        return found


def _imminent(conflict: Conflict, now_s: float, dt_s: float) -> bool:
    return conflict.time_s <= now_s + dt_s


def simulate(
    problem: PlanningProblem,
    true_tracks: Sequence[Track],
    sim: SimulationConfig,
    zones: ZoneFeed | None = None,
    replanner: Replanner | None = None,
) -> Iterator[Event]:
    """Fly ``problem`` among ``true_tracks``; yields the events of the closed loop.

    ``problem.moving_obstacles`` is ignored: what the vehicle knows comes from observing
    ``true_tracks`` as ``sim.observe`` says. At a level the tracks whose band does not reach the
    flight's heights are left out, observed and measured alike
    (:func:`planner.replan.levels.reach`); with a :class:`~planner.replan.levels.LevelReplanner`
    the plans have heights, conflicts and the flown path are measured in height and the done
    event carries the heights flown. ``zones`` are published at their times
    (:mod:`planner.replan.published`): from the step that reaches a zone's time the flight plans
    on the map with it, and where the rest of its plan meets the zone it replans from where it
    is (a :class:`ReplanEvent` of cause ``zone_published``); without such a plan it ends
    ``no_safe_plan``, and within the zone's clearance already ``inside_zone``. The flown path's
    ``min_clearance_m`` is measured on the map it departed on. ``replanner`` makes every plan
    and measures that clearance (:mod:`planner.replan.replanner`; by default the problem's own
    map; on a city, :class:`planner.city.flights.CityReplanner`).
    """
    feed = zones or ZoneFeed()
    replanner = replanner or GridReplanner()
    departure = problem
    levels = isinstance(replanner, LevelReplanner)
    true_tracks = reach(true_tracks, problem.uav.altitude, levels)
    rules = replace(feed.rules, chooses_level=levels)
    flight = _Flight([0.0], [np.asarray(problem.start, dtype=float)])
    predictions = _Predictions()
    plan: PlanResult | None = None
    failure = ""
    zone_met: str | None = None  # a published zone the plan meets: replan from here
    published_until = -math.inf
    for step in range(sim.max_steps + 1):
        problem.deadline.check("simulation")
        now = step * sim.dt_s if plan is None else min(step * sim.dt_s, float(plan.times_s[-1]))
        position = flight.hold(now) if plan is None else flight.fly(plan, now)
        if plan is not None and now >= plan.times_s[-1]:
            yield _done(departure, replanner, flight, true_tracks, "reached", step)
            return
        if step and sim.progress_every and step % sim.progress_every == 0:
            yield ProgressEvent(step, now, (float(position[0]), float(position[1])))
        began = (time.perf_counter(), time.thread_time())
        due = feed.due(published_until, now)
        published_until = now
        news = publish_each(problem, plan, due, (now, position), rules)
        if news.inside is not None:
            flight.timed(began, False)
            detail = str(InsideZoneError(news.inside, now))
            yield _done(departure, replanner, flight, true_tracks, "inside_zone", step, detail)
            return
        problem, zone_met = news.problem, news.met or zone_met
        predictions.observe(true_tracks, now, sim, problem.uav.required_clearance_m)
        assert predictions.pack is not None
        conflict = None
        if plan is not None:
            conflict = predictions.conflict(plan, now, sim.horizon_s, problem.uav.altitude)
            if conflict is None and zone_met is None:
                flight.timed(began, False)
                continue
        situation = Situation(position, now, predictions.pack, sim.horizon_s)
        try:
            wanted = None if zone_met is not None else conflict  # a zone: a fresh plan
            fresh, reason = _fix(replanner, problem, plan, wanted, situation, sim)
            flight.timed(began, True)
        except NoSafePlanError as error:
            flight.timed(began, True)
            failure = str(error)
            if zone_met is not None:
                failure = f"no plan keeps out of the published zone {zone_met!r}: {failure}"
                break
            waiting = problem.uav.can_hover and now < sim.wait_for_plan_s
            if plan is None and (isinstance(error, BeyondHorizonError) or not waiting):
                break  # no first plan, and no (more) waiting for one: none that waiting mends
            if conflict is not None and _imminent(conflict, now, sim.dt_s):
                break
            continue  # hover (no plan yet) or keep the plan; try again at the next step
        if plan is None:
            yield PlanEvent(fresh)
        else:
            flight.replans += 1
            if zone_met is not None:
                reason = zone_reason(reason, zone_met)
            yield ReplanEvent(fresh, reason)
        plan, zone_met = fresh, None
        predictions.checked_until_s = -math.inf  # a new plan is checked whole
    else:
        yield _done(departure, replanner, flight, true_tracks, "timeout", sim.max_steps)
        return
    yield _done(departure, replanner, flight, true_tracks, "no_safe_plan", step, failure)
