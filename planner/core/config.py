"""The planner's tuning as frozen dataclasses, with the paper's values as defaults.

The vehicle's own settings (its size, speed and vertical envelope) are
:mod:`planner.core.vehicle`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "Algorithm",
    "APFConfig",
    "CorridorConfig",
    "GridSearch",
    "LevelConfig",
    "PlannerConfig",
    "ShortcutKeep",
    "TautConfig",
    "TimeAwareConfig",
]


class Algorithm(StrEnum):
    """The planners on offer: the hybrid and its baselines.

    ``astar_smooth`` is plain A* with the same clearance-keeping shortcuts as ``astar_apf``: the
    any-angle baseline a user would pick instead, and the one headline ratios are taken against.
    """

    ASTAR_APF = "astar_apf"
    ASTAR_SMOOTH = "astar_smooth"
    ASTAR = "astar"
    APF = "apf"


@dataclass(frozen=True)
class APFConfig:
    """Artificial-potential-field gains and loop bounds.

    ``attraction_gain`` and ``danger_distance_m`` are the paper's (5 and 6 m).
    ``goal_exponent`` is Ge and Cui's ``n``: the repulsion fades as the UAV nears its
    target, which gives the two repulsive components (obstacle-to-UAV, UAV-to-target).
    """

    attraction_gain: float = 5.0
    repulsion_gain: float = 20.0
    danger_distance_m: float = 6.0
    goal_exponent: float = 2.0
    step_m: float = 0.25
    max_iterations: int = 20_000
    oscillation_window: int = 40


class ShortcutKeep(StrEnum):
    """What a shortcut must keep: each stretch's own clearance, or only the path's bottleneck."""

    STRETCH = "stretch"
    BOTTLENECK = "bottleneck"


@dataclass(frozen=True)
class TautConfig:
    """Bounds of the taut pass (:mod:`planner.static.taut.tautening`) that follows the shortcuts.

    The vertices are relaxed for at most ``sweeps`` sweeps, until none moves the length by
    more than ``tolerance_m``; a move is found by ``bisection_steps`` halvings. Then, for
    ``bend_splits`` rounds, each bend gets two more vertices where that shortens (an arc round
    a corner), and the sweeps run again.
    """

    sweeps: int = 12
    bisection_steps: int = 8
    tolerance_m: float = 1e-3
    bend_splits: int = 1


@dataclass(frozen=True)
class TimeAwareConfig:
    """Tuning of the time-aware planner used when moving obstacles are given.

    The step cost is the A* cost times ``1 + U``, with ``U`` the velocity-aware repulsion of
    the movers (Ge and Cui): ``repulsion_gain * (1/g - 1/danger_distance_m)`` where ``g`` is
    the gap beyond the required separation less the braking distance
    ``v_closing**2 / (2 * max_deceleration_mps2)`` (held at ``repulsion_floor_m``), and 0
    when the mover is not closing. Waiting costs ``wait_weight`` times the flight of the same
    duration. A departure whose edge loses separation is retried ``retry_step_s`` later, at
    most ``max_retries`` times; ``horizon_s`` bounds how late a plan may arrive. A plan at a
    level whose take-off climb (or landing descent) meets a mover in height waits on the
    ground before it takes off, ``ground_wait_step_s`` longer each try, at most
    ``max_ground_waits`` times (:mod:`planner.timed.at_level`).
    """

    wait_weight: float = 1.0
    repulsion_gain: float = 2.0
    danger_distance_m: float = 6.0
    max_deceleration_mps2: float = 3.0
    repulsion_floor_m: float = 0.25
    retry_step_s: float = 0.25
    max_retries: int = 24
    horizon_s: float = 3600.0
    ground_wait_step_s: float = 1.0
    max_ground_waits: int = 120


class GridSearch(StrEnum):
    """How the grid planners search: through a corridor of blocks first, or the whole grid.

    ``corridor`` (:mod:`planner.search.corridor`) routes over blocks of cells, then searches the
    cells in a band around that route (the whole grid where the band holds no path): same
    cells and steps, a fraction of the work, a path whose cost may exceed the grid optimum
    where the best path leaves the band. ``full`` is exact A* on the whole grid.
    """

    CORRIDOR = "corridor"
    FULL = "full"


@dataclass(frozen=True)
class CorridorConfig:
    """The corridor search's blocks (``block_cells`` cells a side) and band (blocks each side).

    >>> CorridorConfig().block_cells, CorridorConfig().band_blocks
    (4, 1)
    """

    block_cells: int = 4
    band_blocks: int = 1


@dataclass(frozen=True)
class LevelConfig:
    """How a plan at a level chooses its level (:mod:`planner.static.levels`).

    A level's cost is its horizontal flight time plus ``climb_weight`` times its climbing
    time plus its descending time (1: flight time alone; above 1 weighs the energy of
    climbing). At most ``max_levels`` levels are planned: the preferred cruise first, then
    the levels where the obstacles near the plans change (just over a roof, just under a
    zone's floor, the band's bottom), cheapest climb first, and none whose climb alone
    already costs more than the best plan so far. ``near_m`` is how far from a plan an
    obstacle counts as one it passes round. A plan may change level within the flight
    (:mod:`planner.static.level_changes`) among at most ``change_levels`` of the levels tried
    (fewer than 2: never), and among no more than ``max_change_nodes`` cells of all its levels
    together (its search keeps about 28 bytes a cell of each level: 8 million, 224 MB; a map
    of more cells changes level among fewer levels, one of more than half of it: never).
    """

    climb_weight: float = 1.0
    max_levels: int = 4
    near_m: float = 6.0
    change_levels: int = 4
    max_change_nodes: int = 8_000_000


@dataclass(frozen=True)
class PlannerConfig:
    """How a plan is made.

    ``potential_weight`` scales the repulsive potential in the A* step cost
    ``length * (1 + potential_weight * 0.5 * (1/d - 1/rho)**2 + danger_band_weight * [d < rho])``;
    the band's weight is what a metre within the danger distance costs beyond its length (it
    buys down the share of length flown there); both 0 make it plain A*.
    An APF detour is kept when it is at most ``detour_max_stretch`` times as long as the
    stretch it replaces and raises its clearance by ``detour_min_gain_m``. A shortcut keeps
    the clearance of the stretch it replaces (``shortcut_keeps``), capped at
    ``shortcut_cap_m`` (``None``: the danger distance), less ``shortcut_slack_cells`` of a
    cell (it straightens the grid's half-cell wiggles: 50 waypoints become 11 on the demo
    plan), and never less than the required clearance. ``tautening`` then slides the vertices
    off the cell centres (``taut`` bounds it), each segment keeping exactly what its shortcut
    had to keep (checked on the polygons' edges). ``margin_keep`` names ``astar_apf``'s trade
    between margin and length: 1 (the default) keeps each stretch's exact clearance up to the
    danger distance (the objective: the shortest path that keeps, everywhere, the clearance
    the street allows up to the danger distance); 0 keeps only the grid field's cautious
    value of it less the slack (shorter and closer to the walls: the behaviour before issue
    23, with the APF detours, which run only then); between, that share of the way up.
    With ``max_length_ratio`` the path is at most that many times as long as
    ``astar_smooth``'s (one more search gives that length); where it would be longer, detours
    are dropped and the potential weakened.
    ``deadline_s`` bounds the whole plan when the caller gives no deadline of its own.
    An endpoint whose own cell is not free joins the grid by a straight leg (checked exactly)
    to a free cell centre at most ``join_radius_cells`` cells away. ``grid_search`` says how
    the grid planners search (:class:`GridSearch`; ``corridor`` tuned by ``corridor``).
    ``levels`` tunes the choice of a plan's level (:class:`LevelConfig`).
    """

    algorithm: Algorithm = Algorithm.ASTAR_APF
    apf: APFConfig = APFConfig()
    potential_weight: float = 40.0
    danger_band_weight: float = 0.1
    smoothing: bool = True
    local_detours: bool = True
    detour_max_stretch: float = 1.25
    detour_min_gain_m: float = 0.05
    shortcut_keeps: ShortcutKeep = ShortcutKeep.STRETCH
    shortcut_cap_m: float | None = None
    shortcut_slack_cells: float = 0.5
    margin_keep: float = 1.0
    tautening: bool = True
    taut: TautConfig = TautConfig()
    max_length_ratio: float | None = None
    deadline_s: float = 10.0
    join_radius_cells: float = 3.0
    grid_search: GridSearch = GridSearch.CORRIDOR
    corridor: CorridorConfig = CorridorConfig()
    time_aware: TimeAwareConfig = TimeAwareConfig()
    levels: LevelConfig = LevelConfig()

    @property
    def shortcut_keeps_at_most_m(self) -> float:
        """The most a shortcut keeps of its stretch's clearance: the cap, else the danger distance.

        >>> PlannerConfig().shortcut_keeps_at_most_m
        6.0
        >>> PlannerConfig(shortcut_cap_m=3.0).shortcut_keeps_at_most_m
        3.0
        """
        if self.shortcut_cap_m is None:
            return self.apf.danger_distance_m
        return self.shortcut_cap_m
