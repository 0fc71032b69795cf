"""Zones published during a flight: whether one concerns it, whether its plan meets it, the map.

An authority may publish a no-fly zone while a flight is in the air (an accident, a fire). The
closed loop (:func:`planner.replan.loop.simulate`) and a live session
(:class:`planner.replan.session.ReplanSession`) take it at its time: :func:`publish` says what
it changes. A zone concerns the flight when it holds at some time from now to the planner's
horizon (its periods on the flight's clock, :class:`~planner.core.zones.ZoneTerms`; a zone whose
authorisation the flight holds never does) and reaches the flight's height (with the vertical
clearance: the level of its plan where that has one, before the first plan of a flight that
chooses its level any level of its envelope, else the preferred cruise, as a flat closed loop
flies at it; a flat flight meets every zone). A zone that does not concern it is dropped: the
loop's maps hold their obstacles at every time (and a flat flight's at every height), so adding
it would forbid what it does not. One that does is added to the flight's map (built by the
:class:`ZoneRules`' maker, within the decision's deadline), and the rest of the plan is checked
against it exactly (:func:`planner.problem.zone_times.zones_near_flight`: from now on, in its
periods): where the plan meets it the caller replans from the vehicle's position and time. A
vehicle already within its clearance there cannot plan out on a map where the zone is an
obstacle: :func:`publish` says so (``inside``) and the caller ends (the loop's ``inside_zone``
status) or refuses it (:class:`InsideZoneError`, a session).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import shapely

from planner.core.errors import PlanningError
from planner.core.heights import band_reaches
from planner.core.types import Obstacle, PlanResult
from planner.core.zones import ActivePeriod, ZoneTerms
from planner.problem.added_zones import ZoneMaps, map_with_zone
from planner.problem.problem import PlanningProblem
from planner.problem.zone_times import ZoneClearance, zones_near_flight
from planner.replan.step import ReplanReason

__all__ = [
    "InsideZoneError",
    "Publications",
    "PublishedZone",
    "ZoneFeed",
    "ZoneNews",
    "ZoneRules",
    "publish",
    "publish_each",
    "zone_reason",
]


class InsideZoneError(PlanningError):
    """The vehicle is within the required clearance of a zone published where it flies.

    ``obstacle_id`` names the zone, ``time_s`` when (flight clock). The zone is not taken: the
    plan is unchanged.
    """

    code = "inside_zone"

    def __init__(self, zone_id: str, time_s: float) -> None:
        super().__init__(
            f"the vehicle is within its clearance of zone {zone_id!r}, published at "
            f"t = {time_s:g} s where it flies: no plan leaves a no-fly zone"
        )
        self.obstacle_id = zone_id
        self.time_s = time_s


@dataclass(frozen=True)
class PublishedZone:
    """A no-fly zone published ``at_s`` seconds after departure (the flight's clock)."""

    at_s: float
    zone: Obstacle


@dataclass(frozen=True)
class ZoneRules:
    """How published zones are read: the flight's zone terms, and who builds the maps with them.

    ``terms`` puts a zone's periods on the flight's clock and names its authorisations;
    ``maps`` builds the map with a zone (:func:`~planner.problem.added_zones.map_with_zone`;
    the service passes one that builds through its map cache, within its budget).
    ``chooses_level``: the flight flies the level its plans choose
    (:class:`planner.replan.levels.LevelReplanner`; the loop and the session set it).
    """

    terms: ZoneTerms = ZoneTerms()
    maps: ZoneMaps = map_with_zone
    chooses_level: bool = False


@dataclass(frozen=True)
class ZoneFeed:
    """The zones a simulated flight is told of, each at its time, and how they are read."""

    published: tuple[PublishedZone, ...] = ()
    rules: ZoneRules = field(default_factory=ZoneRules)

    def due(self, since_s: float, now_s: float) -> tuple[PublishedZone, ...]:
        """The zones published after ``since_s`` and by ``now_s``, in their order of time.

        >>> import shapely
        >>> zone = Obstacle("z", shapely.box(0, 0, 1, 1))
        >>> feed = ZoneFeed((PublishedZone(5.0, zone), PublishedZone(0.0, zone)))
        >>> [z.at_s for z in feed.due(-1.0, 0.0)], [z.at_s for z in feed.due(0.0, 5.0)]
        ([0.0], [5.0])
        """
        ordered = sorted(self.published, key=lambda item: item.at_s)
        return tuple(item for item in ordered if since_s < item.at_s <= now_s)


@dataclass(frozen=True)
class ZoneNews:
    """What a published zone changes: the problem on the map with it, and the plan's fate.

    ``meets``: the rest of the plan comes near the zone while it holds (replan);
    ``inside``: the vehicle is within its clearance now (no plan leaves it).
    """

    problem: PlanningProblem
    meets: bool = False
    inside: bool = False


def publish(
    problem: PlanningProblem,
    plan: PlanResult | None,
    zone: Obstacle,
    now: tuple[float, np.ndarray],
    rules: ZoneRules,
) -> ZoneNews:
    """What ``zone``, published at ``now`` (time, the vehicle's position), does to the flight.

    ``plan`` is the current one (None before the first); the map with the zone is built only
    when the zone concerns the flight (module doc).
    """
    now_s, position = float(now[0]), np.asarray(now[1], dtype=float)
    if not _concerns(problem, plan, zone, rules, now_s):
        return ZoneNews(problem)
    clearance = _clearance(problem)
    near = shapely.distance(shapely.Point(position), zone.geometry) < clearance.horizontal_m
    meets = plan is None or _plan_meets(plan, zone, rules.terms, now_s, clearance)
    if near and meets:
        return ZoneNews(problem, meets=True, inside=True)
    city = rules.maps(problem.city, zone, problem.deadline)
    return ZoneNews(replace(problem, city=city), meets=meets and plan is not None)


def _concerns(
    problem: PlanningProblem,
    plan: PlanResult | None,
    zone: Obstacle,
    rules: ZoneRules,
    now_s: float,
) -> bool:
    """Whether the zone holds at some time from now to the horizon, at the flight's height."""
    terms = rules.terms
    if zone.authorization is not None and zone.authorization in terms.authorizations:
        return False
    horizon_s = max(problem.config.time_aware.horizon_s, now_s)
    windows = [terms.window_s(period) for period in zone.active] or [(-math.inf, math.inf)]
    if not any(start <= horizon_s and end >= now_s for start, end in windows):
        return False
    altitude = problem.uav.altitude
    if altitude is None:
        return True
    low = high = altitude.preferred_cruise_m
    if plan is not None and plan.level is not None:
        low = high = plan.level.cruise_m  # the level flown
    elif plan is None and rules.chooses_level:
        low, high = altitude.min_m, altitude.max_m  # the level is not chosen yet
    return band_reaches(zone.base_m, zone.top_m, low, high, altitude.vertical_clearance_m)


def _clearance(problem: PlanningProblem) -> ZoneClearance:
    altitude = problem.uav.altitude
    vertical = altitude.vertical_clearance_m if altitude is not None else 0.0
    return ZoneClearance(problem.uav.required_clearance_m, vertical)


def _plan_meets(
    plan: PlanResult, zone: Obstacle, terms: ZoneTerms, now_s: float, clearance: ZoneClearance
) -> bool:
    """Whether the plan comes near the zone from ``now_s`` on while it holds (exact)."""
    windows = [terms.window_s(period) for period in zone.active] or [(-math.inf, math.inf)]
    ahead = tuple(
        ActivePeriod(max(start, now_s), end, after_departure=True)
        for start, end in windows
        if end >= now_s
    )
    from_now = replace(zone, active=ahead)
    tree = shapely.STRtree([from_now.geometry])
    return bool(zones_near_flight([from_now], tree, plan, terms, clearance))


@dataclass(frozen=True)
class Publications:
    """What the zones published at one step did: the problem now, a zone met, one inside."""

    problem: PlanningProblem
    met: str | None = None
    inside: str | None = None


def publish_each(
    problem: PlanningProblem,
    plan: PlanResult | None,
    zones: Sequence[PublishedZone],
    now: tuple[float, np.ndarray],
    rules: ZoneRules,
) -> Publications:
    """Take the zones published at one step, one after another (:func:`publish`).

    ``met`` names the last zone the plan meets; ``inside`` stops at the first zone the vehicle
    is within (the problem then without it).
    """
    met = None
    for item in zones:
        news = publish(problem, plan, item.zone, now, rules)
        if news.inside:
            return Publications(problem, met, item.zone.id)
        problem = news.problem
        met = item.zone.id if news.meets else met
    return Publications(problem, met)


def zone_reason(reason: ReplanReason, zone_id: str) -> ReplanReason:
    """The reason of a replan made because the plan met the published zone ``zone_id``."""
    return replace(
        reason,
        obstacle_id=zone_id,
        conflict_time_s=math.nan,
        predicted_distance_m=math.nan,
        cause="zone_published",
    )
