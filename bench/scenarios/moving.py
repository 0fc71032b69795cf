"""Seeded moving-obstacle scenarios laid over a static plan: who crosses, meets or surprises it.

Each scenario takes a start-goal pair and the static ``astar_apf`` plan between them (flown at
cruise speed), and times its movers against that plan so that they really interfere:

* ``crossing``: 1 to 10 movers cross the plan at random points at 0.5 to 2 x the UAV's speed,
  each reaching its crossing point within a second of the UAV;
* ``head_on``: a mover flies the plan backwards and meets the UAV mid-way (plus 0-2 crossers);
* ``overtaking``: a mover flies the plan ahead of the UAV at half its speed;
* ``junction``: at the plan's sharpest turn (a street junction) a mover comes down the street
  the UAV turns into, timed to meet it in the junction (a plan with no turn: mid-way, down
  the street ahead);
* ``stop``: a mover heads across the plan and stops on it a few seconds before the UAV comes
  (the ``history`` prediction expects it to go on across);
* ``turn``: a mover flies beside the plan and turns into it shortly before the UAV passes.

Every track starts 5 s before departure, so the ``history`` observer has seen it move.
Movers fly straight lines in the plane; they are not kept out of buildings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner import PlanResult, Track

__all__ = ["KINDS", "Scenario", "make_scenario"]

KINDS = ("crossing", "head_on", "overtaking", "junction", "stop", "turn")
_LEAD_S = 5.0  # tracks begin this long before departure


@dataclass(frozen=True)
class Scenario:
    """One scenario: its map, kind, endpoints, true tracks and the static plan it is timed on."""

    id: str
    map_name: str
    kind: str
    start: tuple[float, float]
    goal: tuple[float, float]
    tracks: tuple[Track, ...]
    static: PlanResult


def _at(plan: PlanResult, t: float) -> np.ndarray:
    return np.array([np.interp(t, plan.times_s, plan.waypoints[:, i]) for i in (0, 1)])


def _heading(plan: PlanResult, t: float) -> np.ndarray:
    ahead, behind = _at(plan, t + 0.25), _at(plan, t - 0.25)
    step = ahead - behind
    norm = float(np.hypot(*step))
    return step / norm if norm > 0 else np.array([1.0, 0.0])


def _rotate(vector: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def _crosser(rng, plan, name, speed_mps, t_cross) -> Track:
    """A straight mover through the plan's point at ``t_cross`` (within a second of it)."""
    point = _at(plan, t_cross)
    side = _rotate(_heading(plan, t_cross), math.pi / 2 * rng.choice([-1, 1]))
    direction = _rotate(side, rng.uniform(-math.pi / 4, math.pi / 4))
    velocity = direction * speed_mps * rng.uniform(0.5, 2.0)
    when = t_cross + rng.uniform(-1.0, 1.0)
    origin = point - velocity * (when + _LEAD_S)
    return Track.constant_velocity(name, rng.uniform(0.3, 1.5), -_LEAD_S, origin, velocity)


def _along(
    plan: PlanResult, name: str, radius: float, speed: float, s0: float, t0: float, backwards: bool
) -> Track:
    """A mover along the plan's polyline (reversed if ``backwards``) from arclength ``s0``.

    ``s0`` is measured along the polyline in the mover's direction; it is there at ``t0``.
    """
    points = plan.waypoints[::-1] if backwards else plan.waypoints
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    samples = [(t0, tuple(np.array([np.interp(s0, arc, points[:, i]) for i in (0, 1)])))]
    for length, point in zip(arc, points, strict=True):
        if length > s0 + 1e-6:
            samples.append((t0 + (length - s0) / speed, tuple(point)))
    if len(samples) == 1:
        samples.append((t0 + 1.0, samples[0][1]))
    return Track.from_samples(name, radius, samples)


def _junction(plan: PlanResult) -> tuple[np.ndarray, float, np.ndarray]:
    """The plan's sharpest turn: its corner, when the UAV is there, the unit way out.

    A plan with no interior waypoint (one straight leg) has no turn: its junction is the
    middle of the leg and the way out is straight on, so the mover comes down the street
    ahead (never a mover parked on the goal, which no plan could avoid).
    """
    points = plan.waypoints
    if len(points) < 3:
        when = 0.5 * float(plan.times_s[-1])
        return _at(plan, when), when, _heading(plan, when)
    steps = np.diff(points, axis=0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    turns = np.abs((np.diff(headings) + np.pi) % (2 * np.pi) - np.pi)
    k = int(np.argmax(turns)) + 1
    out = points[k + 1] - points[k]
    return points[k], float(plan.times_s[k]), out / (float(np.hypot(*out)) or 1.0)


def make_scenario(
    rng: np.random.Generator,
    index: int,
    map_name: str,
    kind: str,
    plan: PlanResult,
    speed_mps: float,
) -> Scenario:
    """One scenario of ``kind`` laid over the static ``plan``."""
    duration = float(plan.times_s[-1])
    tracks: list[Track] = []
    extra = 0
    if kind == "crossing":
        extra = int(rng.integers(1, 11))
    elif kind == "head_on":
        meet = duration * rng.uniform(0.3, 0.7)
        speed = speed_mps * rng.uniform(0.5, 2.0)
        meet_arc = meet * speed_mps
        total = float(np.hypot(*np.diff(plan.waypoints, axis=0).T).sum())
        s_start = max(0.0, total - meet_arc - speed * (meet + _LEAD_S))
        t_start = meet - (total - meet_arc - s_start) / speed
        head_on = _along(plan, "head-on", rng.uniform(0.3, 1.5), speed, s_start, t_start, True)
        if t_start > -_LEAD_S:  # it comes from beyond the goal, on the line of the last leg
            last = plan.waypoints[-1] - plan.waypoints[-2]
            beyond = plan.waypoints[-1] + last / np.hypot(*last) * speed * (t_start + _LEAD_S)
            samples = [(-_LEAD_S, tuple(beyond))] + [
                (float(t), tuple(p))
                for t, p in zip(head_on.times_s, head_on.positions_m, strict=True)
            ]
            head_on = Track.from_samples(head_on.id, head_on.radius_m, samples)
        tracks.append(head_on)
        extra = int(rng.integers(0, 3))
    elif kind == "overtaking":
        ahead = rng.uniform(20.0, 60.0)
        speed = 0.5 * speed_mps
        tracks.append(
            _along(
                plan,
                "slow",
                rng.uniform(0.3, 1.5),
                speed,
                max(0.0, ahead - speed * _LEAD_S),
                -_LEAD_S,
                False,
            )
        )  # noqa: E501
    elif kind == "junction":
        corner, when, out = _junction(plan)
        velocity = -out * speed_mps * rng.uniform(0.5, 2.0)
        origin = corner - velocity * (when + _LEAD_S)
        tracks.append(
            Track.constant_velocity("junction", rng.uniform(0.3, 1.5), -_LEAD_S, origin, velocity)
        )  # noqa: E501
    elif kind == "stop":
        t_cross = duration * rng.uniform(0.3, 0.7)
        point = _at(plan, t_cross)
        side = _rotate(_heading(plan, t_cross), math.pi / 2)
        speed = speed_mps * rng.uniform(0.5, 2.0)
        stop_at = t_cross - rng.uniform(2.0, 8.0)
        origin = point - side * speed * (stop_at + _LEAD_S)
        samples = [
            (-_LEAD_S, tuple(origin)),
            (stop_at, tuple(point)),
            (stop_at + 1.0, tuple(point)),
        ]
        tracks.append(Track.from_samples("stopper", rng.uniform(0.3, 1.5), samples))
    elif kind == "turn":
        t_cross = duration * rng.uniform(0.3, 0.7)
        point = _at(plan, t_cross)
        heading = _heading(plan, t_cross)
        side = _rotate(heading, math.pi / 2 * rng.choice([-1, 1]))
        speed = speed_mps * rng.uniform(0.5, 2.0)
        lead = rng.uniform(3.0, 6.0)  # seconds between the turn and the crossing
        corner = point + side * speed * lead
        before = corner - heading * speed * (t_cross - lead + _LEAD_S)
        after = point - side * speed * lead
        samples = [
            (-_LEAD_S, tuple(before)),
            (t_cross - lead, tuple(corner)),
            (t_cross + lead, tuple(after)),
        ]
        tracks.append(Track.from_samples("turner", rng.uniform(0.3, 1.5), samples))
    else:
        raise ValueError(f"unknown scenario kind {kind!r}")
    for j in range(extra):
        tracks.append(_crosser(rng, plan, f"x{j}", speed_mps, duration * rng.uniform(0.15, 0.85)))
    start = (float(plan.waypoints[0, 0]), float(plan.waypoints[0, 1]))
    goal = (float(plan.waypoints[-1, 0]), float(plan.waypoints[-1, 1]))
    return Scenario(
        f"{map_name}-{index:03d}-{kind}", map_name, kind, start, goal, tuple(tracks), plan
    )
