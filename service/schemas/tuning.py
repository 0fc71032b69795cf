"""A request's vehicle and planner settings, with the planner's defaults (the paper's values)."""

from __future__ import annotations

from pydantic import Field

from planner import Algorithm, APFConfig, PlannerConfig, UAVConfig
from service.schemas.common import AlgorithmName, Flag, Number, StrictModel

__all__ = ["PlannerSettings", "UAVSettings"]

_UAV, _APF, _PLANNER = UAVConfig(), APFConfig(), PlannerConfig()  # defaults come from the planner


class UAVSettings(StrictModel):
    """The vehicle; the required clearance from obstacles is radius_m + safety_distance_m."""

    radius_m: Number = Field(
        _UAV.radius_m, gt=0, le=50, description="UAV radius in metres.", examples=[0.5]
    )
    speed_mps: Number = Field(
        _UAV.speed_mps,
        ge=0.1,
        le=100,
        description="Cruise speed in metres per second.",
        examples=[4.0],
    )
    safety_distance_m: Number = Field(
        _UAV.safety_distance_m,
        ge=0,
        le=100,
        description="Extra distance kept from obstacles, in metres.",
        examples=[0.6],
    )
    cruise_altitude_m: Number = Field(
        30.0,
        gt=0,
        le=10_000,
        description="Flight altitude above the take-off point, in metres (mission formats).",
        examples=[30.0],
    )
    can_hover: Flag = Field(
        _UAV.can_hover,
        description="Whether the vehicle may hold still (a multirotor): a plan around moving "
        "obstacles may then wait in place.",
        examples=[True],
    )


class PlannerSettings(StrictModel):
    """How the plan is made; defaults are the paper's."""

    algorithm: AlgorithmName = Field(
        _PLANNER.algorithm,
        description="astar_apf (A* on an APF cost, APF detours, smoothing), astar_smooth (plain "
        "A* with the same clearance-keeping shortcuts), astar or apf.",
        examples=[Algorithm.ASTAR_APF.value],
    )
    attraction_gain: Number = Field(
        _APF.attraction_gain,
        gt=0,
        le=1_000,
        description="APF attraction gain (unitless).",
        examples=[_APF.attraction_gain],
    )
    repulsion_gain: Number = Field(
        _APF.repulsion_gain,
        ge=0,
        le=10_000,
        description="APF repulsion gain (unitless).",
        examples=[_APF.repulsion_gain],
    )
    danger_distance_m: Number = Field(
        _APF.danger_distance_m,
        gt=0,
        le=500,
        description="Distance within which obstacles repel, in metres.",
        examples=[_APF.danger_distance_m],
    )
    potential_weight: Number = Field(
        _PLANNER.potential_weight,
        ge=0,
        le=10_000,
        description="Weight of the repulsive potential in the A* step cost (0: plain A*).",
        examples=[_PLANNER.potential_weight],
    )
    shortcut_cap_m: Number | None = Field(
        _PLANNER.shortcut_cap_m,
        gt=0,
        le=500,
        description=(
            "The most a shortcut keeps of the clearance its stretch had, in metres "
            "(null: the danger distance). Lower keeps less where the streets are wide and "
            "gives shorter paths."
        ),
        examples=[None, 3.0],
    )
    smoothing: Flag = Field(
        _PLANNER.smoothing, description="Any-angle shortcutting of the grid path.", examples=[True]
    )
    local_detours: Flag = Field(
        _PLANNER.local_detours,
        description="APF detours near obstacles (astar_apf); they run only with margin_keep 0.",
        examples=[True],
    )
    margin_keep: Number = Field(
        _PLANNER.margin_keep,
        ge=0,
        le=1,
        description=(
            "astar_apf's trade between margin and length: 1 keeps, through the shortcuts and "
            "the taut pass, each stretch's exact clearance up to the danger distance; 0 keeps "
            "only the grid field's cautious value (shorter, closer to the walls, with the APF "
            "detours); between, that share of the way up."
        ),
        examples=[_PLANNER.margin_keep, 0.5],
    )
