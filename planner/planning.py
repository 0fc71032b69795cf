"""The public facade: ``plan`` a path on obstacles or a built map, ``astar_grid`` on a bare grid.

:func:`plan` takes loose arguments and checks them into a
:class:`~planner.problem.problem.PlanningProblem`; :func:`plan_problem` plans a problem.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from planner.core.config import Algorithm, PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import InvalidPointError
from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.geometry.metrics import SearchFacts, measure
from planner.moving.bands import tracks_in_reach
from planner.moving.tracks import Track
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan
from planner.problem.subsets import subset_map
from planner.problem.zone_plans import ZonePlans, plan_in_zone_times
from planner.problem.zone_times import ZoneClearance
from planner.problem.zone_windows import TimedZone, timed_zones
from planner.problem.zones import holding as holding_zones
from planner.search.astar import astar_search
from planner.static.baselines import plan_apf, plan_astar, plan_astar_smooth
from planner.static.hybrid import plan_astar_apf
from planner.static.levels import LevelPlanner, LevelRequest, plan_at_levels
from planner.static.soft_choice import cheaper_of_soft
from planner.timed.at_level import MoverLevelPlanner, plan_at_level_among
from planner.timed.pipeline import check_ends_join, plan_reactive, plan_timed

__all__ = [
    "astar_grid",
    "level_flight",
    "measured",
    "plan",
    "plan_problem",
    "static_polyline",
]

_PLANNERS = {
    Algorithm.ASTAR: plan_astar,
    Algorithm.APF: plan_apf,
    Algorithm.ASTAR_APF: plan_astar_apf,
    Algorithm.ASTAR_SMOOTH: plan_astar_smooth,
}

# Set once the kernels are compiled (or loaded from numba's cache): compiling takes seconds
# and must never count against a plan's deadline, so the first plan of a process waits for it.
_KERNELS_READY = threading.Event()


def _warm_up() -> None:
    """Compile every kernel: :mod:`planner.warmup`, the layer above, whose tiny plans come here."""
    from planner.warmup import warm_up

    warm_up()


def plan(
    city: PlanningMap,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    algorithm: str | Algorithm = Algorithm.ASTAR_APF,
    uav: UAVConfig | None = None,
    config: PlannerConfig | None = None,
    deadline: Deadline | None = None,
    moving_obstacles: Sequence[Track] = (),
    zones: ZoneTerms | None = None,
) -> PlanResult:
    """Plan a path from ``start`` to ``goal`` (metres) and measure it exactly.

    ``city`` is a map from :func:`planner.build_map` (built once, planned on many times).
    ``algorithm`` is ``astar_apf``, ``astar`` or ``apf`` (or ``astar_smooth``); ``config``
    carries the tuning and ``uav`` the vehicle. ``deadline`` (else one of ``config.deadline_s``
    from now) bounds the whole call, checks and metrics included; past it the call raises
    :class:`planner.PlanningTimeoutError`, and once it is cancelled
    :class:`planner.PlanningCancelledError`. The first call of a process compiles the kernels
    first (:func:`warm_up`, seconds): a default deadline starts after that.

    With ``uav.altitude`` (:class:`planner.core.vehicle.AltitudeConfig`) the plan is at a level
    (:mod:`planner.static.levels`): over and under what the level clears, round what reaches
    it, with vertical legs at its ends (or, where that costs less or is the only way, it
    changes level within the flight: :mod:`planner.static.level_changes`,
    ``result.level.changes``); ``start`` and ``goal`` may then be ``(x, y, z)`` in the air
    (else on the ground) and ``result.level`` holds the height of every waypoint. Without it
    the plan is flat: every obstacle is a wall at every height.

    With ``moving_obstacles`` (:class:`planner.moving.tracks.Track`, on a clock where the UAV
    departs at t = 0) the plan is time-aware (:mod:`planner.timed.pipeline`): it keeps the
    separation from every track at every instant, may wait (``uav.can_hover``), and its
    metrics carry the separations. With ``uav.altitude`` a track whose band of heights stays
    clear of the envelope's (:mod:`planner.moving.bands`) is left out, and where every track
    is the plan is made as without them; else the plan keeps to one level
    (:mod:`planner.timed.at_level`: the level chosen as without movers, the stretch at it
    time-aware among the tracks whose band meets the level, the vertical legs checked against
    every track while they pass through its band, a wait on the ground before take-off where
    the climb meets one). It raises :class:`planner.NoSafePlanError` where no plan keeps them
    (an endpoint that no grid joins raises :class:`planner.PointNotJoinedError` first, as
    without movers). The grid algorithms take it (``astar_apf`` with the potential,
    ``astar_smooth`` without, ``astar`` without shortcuts); ``apf`` is the reactive,
    velocity-aware descent.

    ``zones`` (:class:`planner.core.zones.ZoneTerms`: the departure and the authorisations)
    leave out the zones that do not hold for this flight: those whose active periods miss
    ``[0, config.time_aware.horizon_s]`` after the departure and those whose authorisation it
    holds (:mod:`planner.problem.zones`); the plan runs on the map of the rest (built once per
    set and kept on the map). A zone that holds only in periods is kept out of only while it
    holds: the path may cross it before it opens or after it closes
    (:mod:`planner.problem.zone_times`). Without ``zones`` every zone holds at every time.

    >>> block = [(8, 4), (12, 4), (12, 16), (8, 16)]
    >>> from planner import build_map
    >>> city = build_map([block], bounds=(0, 0, 20, 20))
    >>> result = plan(city, (2, 10), (18, 10))
    >>> result.status.value, result.metrics.min_clearance_m >= 1.1
    ('reached', True)
    >>> round(float(result.times_s[-1] * 4.0), 6) == round(result.metrics.length_m, 6)
    True
    >>> plan(city, (10, 10), (18, 10))
    Traceback (most recent call last):
    ...
    planner.core.errors.PointInObstacleError: start (10, 10) is inside obstacle '0'
    """
    if not isinstance(city, PlanningMap):
        raise TypeError("plan() takes a map: build_map(obstacles, bounds=...), then plan on it")
    if not _KERNELS_READY.is_set():
        _warm_up()
    started = time.perf_counter()
    config = config or PlannerConfig()
    deadline = deadline if deadline is not None else Deadline.after(config.deadline_s)
    config = replace(config, algorithm=Algorithm(algorithm))
    uav = uav or UAVConfig()
    movers = tracks_in_reach(moving_obstacles, uav.altitude)  # none: as without them
    call = _Call(city, start, goal, uav, config, deadline, movers, started)
    if zones is None or len(city.world.ruled) == 0:
        return call.on(None)
    holding = holding_zones(city.world, zones, config.time_aware.horizon_s)
    altitude = uav.altitude
    clearance = ZoneClearance(
        uav.required_clearance_m, altitude.vertical_clearance_m if altitude else 0.0
    )
    return plan_in_zone_times(city.world, holding, zones, clearance, call.zone_plans(zones))


@dataclass(frozen=True)
class _Call:
    """One call of :func:`plan`, its arguments read: planned on some of the map's obstacles."""

    city: PlanningMap
    start: Sequence[float]
    goal: Sequence[float]
    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline
    movers: tuple[Track, ...]
    started: float

    def zone_plans(self, terms: ZoneTerms) -> ZonePlans:
        """How :func:`plan_in_zone_times` plans this call: time-aware with zones where it can.

        A plan by a grid algorithm can keep zones with periods out in their windows (the
        time-aware search), flat or at a level; ``apf`` (the reactive descent, which never
        waits) cannot.
        """
        if self.config.algorithm is Algorithm.APF:
            return ZonePlans(self.on)
        in_windows = partial(self.in_windows, terms=terms)
        return ZonePlans(self.on, in_windows, moving=bool(self.movers))

    def in_windows(self, holding: np.ndarray, zones: np.ndarray, terms: ZoneTerms) -> PlanResult:
        """The time-aware plan on ``holding``'s obstacles with ``zones`` out only in windows.

        At a level: the level chosen on ``holding``'s, its stretch time-aware with the zones.
        """
        timed = timed_zones(self.city, zones.tolist(), terms, self.deadline)
        if self.uav.altitude is not None:
            return self._at_level(holding, timed)
        city = subset_map(self.city, holding, self.deadline)
        problem = replace(self._problem(city), timed_zones=timed)
        return plan_problem(problem, self.started)

    def _problem(self, city: PlanningMap) -> PlanningProblem:
        """The flat problem on ``city`` (endpoints on the ground)."""
        _refuse_heights(self.start, "start")
        _refuse_heights(self.goal, "goal")
        return PlanningProblem.checked(
            city, self.start, self.goal, self.uav, self.config, self.deadline, self.movers
        )

    def on(self, holding: np.ndarray | None) -> PlanResult:
        """The plan on the obstacles ``holding`` keeps (all by default): at a level, or flat."""
        if self.uav.altitude is not None:
            return self._at_level(holding)
        city = self.city if holding is None else subset_map(self.city, holding, self.deadline)
        return plan_problem(self._problem(city), self.started)

    def _at_level(
        self, holding: np.ndarray | None, zones: tuple[TimedZone, ...] = ()
    ) -> PlanResult:
        """The plan at a level on ``holding``'s obstacles (the movers, ``zones`` in windows)."""
        request = LevelRequest(
            self.city, self.start, self.goal, self.uav, self.config, self.deadline, holding
        )
        return level_flight(request, self.movers, self.started, zones)


def level_flight(
    request: LevelRequest,
    movers: Sequence[Track],
    started: float | None = None,
    zones: tuple[TimedZone, ...] = (),
) -> PlanResult:
    """The plan at a level of :func:`plan`, among the ``movers`` in reach of its envelope.

    At one level among them (:func:`planner.moving.bands.tracks_in_reach`) and time-aware with
    ``zones`` out only in their windows, else as without them; ``planning_ms`` counts from
    ``started`` (by default this call's start). The closed
    loop's first plans at a level: ``LevelReplanner(level_flight)``
    (:class:`planner.replan.levels.LevelReplanner`).
    """
    if not _KERNELS_READY.is_set():
        _warm_up()
    started = time.perf_counter() if started is None else started
    planner = LevelPlanner(_static_route, partial(measured, started=started))
    movers = tracks_in_reach(movers, request.uav.altitude)
    if movers or zones:
        among = MoverLevelPlanner(planner, partial(plan_problem, started=started))
        result = plan_at_level_among(request, movers, among, zones)
    else:
        result = plan_at_levels(request, planner)
    planning_ms = (time.perf_counter() - started) * 1e3  # every level's plan
    return replace(result, metrics=replace(result.metrics, planning_ms=planning_ms))


def _refuse_heights(point: Sequence[float], which: str) -> None:
    """A flat plan's endpoints are on the ground: a third coordinate needs ``uav.altitude``."""
    if len(point) != 3:
        return
    raise InvalidPointError(
        f"{which} has a height (z): only a plan at a level takes one (give uav.altitude)",
        which=which,
        point=(float(point[0]), float(point[1])),
    )


def plan_problem(problem: PlanningProblem, started: float | None = None) -> PlanResult:
    """Plan a checked problem with ``problem.config.algorithm`` and measure it exactly.

    As :func:`plan` does once it has the problem (time-aware with moving obstacles).
    ``started`` is the :func:`time.perf_counter` reading that ``planning_ms`` counts from (by
    default this call's start).
    """
    if not _KERNELS_READY.is_set():
        _warm_up()
    started = time.perf_counter() if started is None else started
    config = problem.config
    if problem.time_aware:
        movers = problem.packed_movers()
        if config.algorithm is Algorithm.APF:
            timed = plan_reactive(problem, movers)
        else:
            check_ends_join(problem)  # the static route's error, not no_safe_plan
            timed = plan_timed(problem, movers)
        planning_ms = (time.perf_counter() - started) * 1e3
        return replace(timed, metrics=replace(timed.metrics, planning_ms=planning_ms))
    return measured(problem, _static_route(problem), started)


def static_polyline(problem: PlanningProblem) -> RawPlan:
    """The static plan of a problem without movers, not yet measured (:func:`measured`).

    For a caller that keeps only part of the polyline (a city window's plan, cut where the
    next begins) and so measures only that part: ``measured(problem, raw, started)`` is what
    :func:`plan_problem` returns for the same problem.
    """
    if not _KERNELS_READY.is_set():
        _warm_up()
    return _static_route(problem)


def _static_route(problem: PlanningProblem) -> RawPlan:
    """The polyline of ``problem.config.algorithm`` without movers, not yet measured."""
    return cheaper_of_soft(problem, _PLANNERS[problem.config.algorithm])


def measured(problem: PlanningProblem, raw: RawPlan, started: float) -> PlanResult:
    """A polyline of ``problem`` measured exactly, ``planning_ms`` counted from ``started``."""
    config, uav = problem.config, problem.uav
    planning_ms = (time.perf_counter() - started) * 1e3
    problem.deadline.check("measuring")
    facts = SearchFacts(
        planning_ms, raw.expanded_nodes, (raw.detours_tried, raw.detours_kept), raw.length_rule
    )
    metrics = measure(
        problem.city.world,
        raw.points,
        uav.speed_mps,
        facts,
        danger_m=config.apf.danger_distance_m,
    )
    path = TimedPath.flown(raw.points, uav.speed_mps)
    return PlanResult(path, metrics, raw.status, config.algorithm.value)


def astar_grid(
    blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> tuple[np.ndarray, float]:
    """Bare A* on a boolean grid of blocked cells: the ``(row, col)`` cells and the length.

    8-connected, no corner cutting, cardinal step 1 and diagonal step sqrt(2).

    >>> blocked = np.zeros((3, 3), dtype=bool)
    >>> blocked[1, 1] = True
    >>> cells, length = astar_grid(blocked, (0, 0), (2, 2))
    >>> cells.tolist(), round(length, 6)
    ([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], 4.0)
    """
    path = astar_search(~np.asarray(blocked, dtype=bool), start, goal)
    return path.cells, path.length_cells
