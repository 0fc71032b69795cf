"""Who makes the closed loop's plans: the problem's own map, or the caller's (a city's windows).

The loop (:func:`planner.replan.loop.simulate`) and a live session
(:class:`planner.replan.session.ReplanSession`) decide when to replan; a :class:`Replanner`
makes the plan and measures the flown path's clearance. :class:`GridReplanner` is the
problem's own map (:func:`planner.replan.step.fix_conflict`: a detour, a local replan, a fresh
time-aware plan); :class:`planner.city.flights.CityReplanner` plans across a city's windows.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from planner.core.types import PlanResult
from planner.problem.problem import PlanningProblem
from planner.replan.step import Conflict, ReplanReason, Situation, fix_conflict

__all__ = ["GridReplanner", "Replanner"]


class Replanner(Protocol):
    """Makes the loop's plans (first, fixed, fresh) and measures what was flown."""

    def fix(
        self,
        problem: PlanningProblem,
        plan: PlanResult | None,
        conflict: Conflict | None,
        situation: Situation,
    ) -> tuple[PlanResult, ReplanReason]:
        """A new plan from the situation's position and time; raises ``NoSafePlanError``."""
        ...

    def flown_clearance_m(self, problem: PlanningProblem, points: np.ndarray) -> float:
        """The exact least distance from the flown polyline to the obstacles."""
        ...


class GridReplanner:
    """The problem's own map: :func:`~planner.replan.step.fix_conflict`, its exact clearance."""

    def fix(
        self,
        problem: PlanningProblem,
        plan: PlanResult | None,
        conflict: Conflict | None,
        situation: Situation,
    ) -> tuple[PlanResult, ReplanReason]:
        """:func:`~planner.replan.step.fix_conflict` on the problem's map."""
        return fix_conflict(problem, plan, conflict, situation)

    def flown_clearance_m(self, problem: PlanningProblem, points: np.ndarray) -> float:
        """Measured on the problem's map (the one the flight departed on)."""
        return problem.city.world.polyline_clearance(points)
