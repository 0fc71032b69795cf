"""A live replanning session: the closed loop's decision, fed observations as they come.

Where :func:`planner.replan.loop.simulate` flies a plan among known true tracks,
:class:`ReplanSession` keeps the last two observations of each obstacle and the vehicle's
reported pose, and replans (:mod:`planner.replan.step`) when a conflict lies ahead on the
predicted tracks or the vehicle has left its plan, and when a zone published during the flight
meets the rest of its plan (:mod:`planner.replan.published`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from planner.core.deadline import Deadline
from planner.core.types import Obstacle
from planner.moving.movers import MoverPack
from planner.moving.tracks import Track
from planner.problem.problem import PlanningProblem
from planner.replan.events import ReplanEvent, SimulationConfig
from planner.replan.levels import LevelReplanner, conflict_ahead, reach
from planner.replan.published import InsideZoneError, ZoneRules, publish, zone_reason
from planner.replan.replanner import GridReplanner, Replanner
from planner.replan.step import Conflict, Situation

__all__ = ["ReplanSession"]


class ReplanSession:
    """A live replanning session: feed it observations and the vehicle's pose as they come.

    The first plan is made on construction (:attr:`plan`, raising the planner's errors) by the
    problem's deadline, and every later decision by it too unless :meth:`bound_by` gives the
    next ones another (a live session gives each step its own); each :meth:`observe` or
    :meth:`update_uav` returns a :class:`ReplanEvent` when the plan changed, else ``None``.
    Observations of one obstacle must come in increasing time; only the last two are kept (the
    prediction needs no more). :meth:`publish_zone` adds a published zone to the session's map,
    read by ``zones`` (the flight's zone terms and the maker of its maps). ``replanner`` makes
    the plans (:mod:`planner.replan.replanner`: by default on the problem's own map).
    """

    def __init__(
        self,
        problem: PlanningProblem,
        sim: SimulationConfig | None = None,
        zones: ZoneRules | None = None,
        replanner: Replanner | None = None,
    ) -> None:
        self.problem = problem
        self.replanner = replanner or GridReplanner()
        self.sim = sim or SimulationConfig()
        self._levels = isinstance(self.replanner, LevelReplanner)
        self.zones = replace(zones or ZoneRules(), chooses_level=self._levels)
        self.time_s = 0.0
        self.position = np.asarray(problem.start, dtype=float)
        self._samples: dict[str, list[tuple[float, tuple[float, float]]]] = {}
        self._radii: dict[str, float] = {}
        first = Situation(self.position, 0.0, self._packed(), 1.0)
        self.plan, _ = self.replanner.fix(problem, None, None, first)

    def bound_by(self, deadline: Deadline) -> None:
        """Make the decisions from now on stop at ``deadline`` (and at its cancellation)."""
        self.problem = replace(self.problem, deadline=deadline)

    @property
    def tracks(self) -> tuple[Track, ...]:
        """The predicted tracks: the problem's known ones and those observed."""
        observed = tuple(
            Track.from_samples(obstacle, self._radii[obstacle], samples)
            for obstacle, samples in self._samples.items()
        )
        return tuple(self.problem.moving_obstacles) + observed

    def observe(
        self, obstacle_id: str, radius_m: float, t_s: float, position: Sequence[float]
    ) -> ReplanEvent | None:
        """Record where an obstacle was at ``t_s``; raises ``InvalidTrackError`` if bad."""
        samples = self._samples.get(obstacle_id, [])
        candidate = [*samples[-1:], (float(t_s), (float(position[0]), float(position[1])))]
        Track.from_samples(obstacle_id, radius_m, candidate)  # validates before it is kept
        self._samples[obstacle_id] = candidate
        self._radii[obstacle_id] = float(radius_m)
        return self._check()

    def update_uav(self, t_s: float, position: Sequence[float]) -> ReplanEvent | None:
        """Record the vehicle's pose; replans if it left its plan or a conflict lies ahead."""
        self.time_s = float(t_s)
        self.position = np.asarray(position, dtype=float)
        expected = self.plan.path.position_at(self.time_s)
        off_by_m = float(np.hypot(*(expected - self.position)))
        if off_by_m > self.sim.dt_s * self.problem.uav.speed_mps:
            return self._replan(None, self._packed())
        return self._check()

    def publish_zone(self, t_s: float, zone: Obstacle) -> ReplanEvent | None:
        """Take a no-fly zone published at ``t_s``; replans if the rest of the plan meets it.

        A ``t_s`` past the last reported pose moves the session's time there, the vehicle where
        its plan has it then. From then on every plan is made on the map with the zone (if it
        concerns the flight: :func:`planner.replan.published.publish`). Raises
        :class:`~planner.replan.published.InsideZoneError` (the zone not taken, the plan kept)
        when the vehicle is within its clearance where the plan meets it, and the planner's
        errors of the map's build or of the replan (the zone then taken, the plan kept).
        """
        if t_s > self.time_s:
            self.time_s = float(t_s)
            self.position = self.plan.path.position_at(self.time_s)
        now = (self.time_s, self.position)
        news = publish(self.problem, self.plan, zone, now, self.zones)
        if news.inside:
            raise InsideZoneError(zone.id, self.time_s)
        self.problem = news.problem
        if not news.meets:
            return None
        event = self._replan(None, self._packed())
        return ReplanEvent(event.plan, zone_reason(event.reason, zone.id))

    def _packed(self) -> MoverPack:
        """The predicted tracks it can meet, packed (once per decision).

        At a level of its choosing (:class:`~planner.replan.levels.LevelReplanner`): those in
        reach of its envelope, each met only in its band.
        """
        uav = self.problem.uav
        met = reach(self.tracks, uav.altitude, self._levels)
        return MoverPack.of(met, uav.required_clearance_m)

    def _check(self) -> ReplanEvent | None:
        movers = self._packed()
        ahead = (self.time_s, self.time_s + self.sim.horizon_s)
        conflict = conflict_ahead(self.plan, movers, ahead, self.problem.uav.altitude)
        return None if conflict is None else self._replan(conflict, movers)

    def _replan(self, conflict: Conflict | None, movers: MoverPack) -> ReplanEvent:
        situation = Situation(self.position, self.time_s, movers, self.sim.horizon_s)
        self.plan, reason = self.replanner.fix(self.problem, self.plan, conflict, situation)
        return ReplanEvent(self.plan, reason)
