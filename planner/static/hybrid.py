"""The ``astar_apf`` pipeline: potential-weighted A*, APF local detours, clearance-keeping cuts.

The objective is the shortest path that keeps, everywhere, the clearance the street allows up
to the danger distance: the potential puts the grid path where the street allows it, and the
shortcuts and the taut pass keep each stretch's exact clearance (``config.margin_keep`` = 1;
0 keeps only the grid field's cautious value less the slack, the behaviour before issue 23).
The APF detours run only with ``margin_keep`` = 0: with the exact floors a detour, checked on
the cautious field, cannot prove more than the stretch keeps already (on the runs the exact
clearance finds within the danger distance, 0 of 203 descents on 48 Hamburg paths were kept;
the paths with and without them were the same), so they would cost time for nothing.
On a map with soft zones the detours are dropped where they would fly more inside the zones
than the route they replace (weight times length inside, exactly); the shortcuts and the taut
pass keep the weighted length in their own way (:mod:`planner.static.smoothing`,
:mod:`planner.static.taut.weighed`).

With ``config.max_length_ratio`` set, the path is at most that many times as long as the
``astar_smooth`` baseline's on the same problem: while it is longer, clearance is traded for
length, first by leaving out the APF detours, then by weakening the potential, at last by
taking the baseline itself. Every pass shares the problem's one deadline.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.core.config import PlannerConfig
from planner.core.types import LengthRule, PlanStatus
from planner.geometry.metrics import path_length
from planner.geometry.soft_zones import soft_lengths
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan, grid_route
from planner.static.baselines import plan_astar_smooth, smoothed
from planner.static.detours import local_detours

__all__ = ["plan_astar_apf"]

# fallback potentials (weight and band), as fractions of the configured one
_WEIGHT_STEPS = ((LengthRule.POTENTIAL_QUARTER, 0.25), (LengthRule.POTENTIAL_SIXTEENTH, 0.0625))


def _detours_run(config: PlannerConfig) -> bool:
    """Whether the APF detours run: asked for, and with the cautious floors only."""
    return config.local_detours and config.margin_keep == 0


def _pass(problem: PlanningProblem, scale: float) -> RawPlan:
    """One pass of the pipeline with ``scale`` times the configured potential."""
    points, expanded = grid_route(problem, scale)
    tried = kept = 0
    if _detours_run(problem.config):
        outcome = local_detours(problem, points)
        if _soft_cost(problem, outcome.points) <= _soft_cost(problem, points) + 1e-9:
            points, tried, kept = outcome.points, outcome.tried, outcome.kept
        else:
            tried = outcome.tried
    raw = RawPlan(points, PlanStatus.REACHED, expanded, tried, kept)
    keep = problem.config.margin_keep
    return smoothed(problem, raw, margin_keep=keep) if problem.config.smoothing else raw


def _soft_cost(problem: PlanningProblem, points: np.ndarray) -> float:
    """What flying ``points`` inside the map's soft zones costs beyond its length (m)."""
    return soft_lengths(problem.city.world.soft_zones, points)[1]


def _fallbacks(problem: PlanningProblem) -> list[tuple[LengthRule, PlanningProblem, float]]:
    """Ever shorter variants, each with its name and potential's scale: no detours, then weaker."""
    config = problem.config
    plain = problem.with_config(replace(config, local_detours=False))
    dropped = (LengthRule.DETOURS_DROPPED, plain, 1.0)
    variants = [dropped] if _detours_run(config) else []
    return variants + [(name, plain, k) for name, k in _WEIGHT_STEPS]


def plan_astar_apf(problem: PlanningProblem) -> RawPlan:
    """The hybrid, within the length budget of ``astar_smooth`` when one is configured.

    The result's ``length_rule`` says which fallback made it (:class:`planner.LengthRule`).
    """
    result = _pass(problem, 1.0)
    ratio = problem.config.max_length_ratio
    if ratio is None:
        return result
    baseline = plan_astar_smooth(problem)
    budget = ratio * path_length(baseline.points) + 1e-9
    expanded = result.expanded_nodes + baseline.expanded_nodes
    action = LengthRule.NOT_FIRED
    for name, variant, scale in _fallbacks(problem):
        if path_length(result.points) <= budget:
            return replace(result, expanded_nodes=expanded, length_rule=action)
        result = _pass(variant, scale)
        expanded += result.expanded_nodes
        action = name
    if path_length(result.points) > budget:
        result, action = baseline, LengthRule.BASELINE
    return replace(result, expanded_nodes=expanded, length_rule=action)
