"""The ablation's variants: which configurations of the planner it plans side by side.

Each variant plans on its own copy of the map (:func:`map_each`): a map keeps the derived grids
of a few potentials only, so variants of different potentials planned in turn on one map would
rebuild their grids on every pair, and the ablation would time that where a service running
one tuning keeps its grids.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from bench.common.datasets import Footprints
from planner import Algorithm, GridSearch, PlannerConfig, PlanningMap, ShortcutKeep, build_map

__all__ = ["BASELINE_NAME", "LENGTH_RULE_RATIO", "RULE_NAME", "VARIANTS", "Variant", "map_each"]

LENGTH_RULE_RATIO = 1.02


@dataclass(frozen=True)
class Variant:
    """One configuration of the ablation."""

    name: str
    algorithm: Algorithm
    config: PlannerConfig


BASELINE_NAME = "astar_smooth"
RULE_NAME = "+ length rule (1.02)"
_BOTTLENECK = ShortcutKeep.BOTTLENECK
_FULL = GridSearch.FULL
_GRID = 0.0  # margin_keep: the grid field's cautious floors (astar_apf before issue 23)
_BANDLESS = PlannerConfig(danger_band_weight=0.0)  # the potential alone (before the band)
VARIANTS = (
    Variant(BASELINE_NAME, Algorithm.ASTAR_SMOOTH, PlannerConfig()),
    Variant(
        "+ potential",
        Algorithm.ASTAR_APF,
        replace(_BANDLESS, local_detours=False, margin_keep=_GRID),
    ),
    Variant("+ detours (grid floors)", Algorithm.ASTAR_APF, replace(_BANDLESS, margin_keep=_GRID)),
    Variant("+ exact floors, no detours", Algorithm.ASTAR_APF, _BANDLESS),
    Variant("+ danger band (astar_apf)", Algorithm.ASTAR_APF, PlannerConfig()),
    Variant(RULE_NAME, Algorithm.ASTAR_APF, PlannerConfig(max_length_ratio=LENGTH_RULE_RATIO)),
    Variant(
        "+ potential, bottleneck cuts",
        Algorithm.ASTAR_APF,
        replace(_BANDLESS, local_detours=False, shortcut_keeps=_BOTTLENECK, margin_keep=_GRID),
    ),
    Variant(
        "+ detours, bottleneck cuts",
        Algorithm.ASTAR_APF,
        replace(_BANDLESS, shortcut_keeps=_BOTTLENECK, margin_keep=_GRID),
    ),
    Variant("astar_smooth, full search", Algorithm.ASTAR_SMOOTH, PlannerConfig(grid_search=_FULL)),
    Variant("astar_apf, full search", Algorithm.ASTAR_APF, PlannerConfig(grid_search=_FULL)),
)


def map_each(footprints: Footprints) -> dict[str, PlanningMap]:
    """One map of the footprints per variant (:func:`plan_variants`)."""
    bounds = footprints.bounds
    return {v.name: build_map(footprints.obstacles, bounds=bounds) for v in VARIANTS}
