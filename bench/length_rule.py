"""What ``PlannerConfig.max_length_ratio`` did on one plan, found by re-running its fallback chain.

The planner does not report which of its fallbacks it took, so the bench re-plans each variant
of the chain as a configuration of its own (the rule switched off) beside the plan with the rule:
the full ``astar_apf``; then without APF detours; then with the potential weight at 1/4 and 1/16;
at last ``astar_smooth`` itself. The first variant within ``ratio x`` the ``astar_smooth`` length
is what the rule should return; :attr:`RuleOutcome.matches_planner` says whether the planner's
own path has that length (a check that the chain here still mirrors ``planner.hybrid``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import partial

from planner import Algorithm, PlannerConfig, PlanningMap, PlanResult, UAVConfig, plan

__all__ = [
    "BASELINE",
    "DETOURS_DROPPED",
    "FALLBACKS",
    "NOT_FIRED",
    "RuleOutcome",
    "explain_length_rule",
    "variant_config",
]

Point = tuple[float, float]
NOT_FIRED = "not fired"
DETOURS_DROPPED = "detours dropped"
BASELINE = "baseline taken"
# (action, keeps the detours, fraction of the potential weight), in the planner's order
FALLBACKS: tuple[tuple[str, bool, float], ...] = (
    (NOT_FIRED, True, 1.0),
    (DETOURS_DROPPED, False, 1.0),
    ("potential weakened to 1/4", False, 0.25),
    ("potential weakened to 1/16", False, 0.0625),
)


@dataclass(frozen=True)
class RuleOutcome:
    """The rule's action on one pair, the budget it applied, and whether the planner agrees."""

    action: str
    budget_m: float
    length_m: float
    matches_planner: bool

    @property
    def fired(self) -> bool:
        """Whether the rule changed the plan (the full ``astar_apf`` path was too long)."""
        return self.action != NOT_FIRED


def variant_config(config: PlannerConfig, detours: bool, weight_fraction: float) -> PlannerConfig:
    """One variant of the chain as a configuration of its own, with the length rule off."""
    return replace(
        config,
        local_detours=config.local_detours and detours,
        potential_weight=config.potential_weight * weight_fraction,
        max_length_ratio=None,
    )


def explain_length_rule(
    city: PlanningMap,
    start: Point,
    goal: Point,
    *,
    ruled: PlanResult,
    config: PlannerConfig,
    uav: UAVConfig,
    known: Mapping[str, PlanResult] | None = None,
) -> RuleOutcome:
    """Which fallback ``ruled`` (planned with ``config.max_length_ratio``) should have taken.

    ``known`` may hold plans already made for some actions (``"not fired"``, ``"detours
    dropped"``, ``"baseline taken"``), so that they are not planned twice.
    """
    known = dict(known or {})
    ratio = config.max_length_ratio
    if ratio is None:
        raise ValueError("explain_length_rule needs a config with max_length_ratio")

    def planned(action: str, make: Callable[[], PlanResult]) -> PlanResult:
        if action not in known:
            known[action] = make()
        return known[action]

    baseline = planned(
        BASELINE,
        partial(plan, city, start, goal, algorithm=Algorithm.ASTAR_SMOOTH, uav=uav, config=config),
    )
    budget = ratio * baseline.metrics.length_m + 1e-9
    action, length = BASELINE, baseline.metrics.length_m
    for name, detours, fraction in FALLBACKS:
        if name == DETOURS_DROPPED and not config.local_detours:
            continue  # without detours configured, the chain goes straight to the weights
        variant = variant_config(config, detours, fraction)
        result = planned(
            name,
            partial(
                plan, city, start, goal, algorithm=Algorithm.ASTAR_APF, uav=uav, config=variant
            ),
        )
        if result.metrics.length_m <= budget:
            action, length = name, result.metrics.length_m
            break
    matches = math.isclose(ruled.metrics.length_m, length, rel_tol=0, abs_tol=1e-6)
    return RuleOutcome(action, budget, length, matches)
