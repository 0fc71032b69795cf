"""A request's vehicle and planner settings, with the planner's defaults (the paper's values)."""

from __future__ import annotations

from pydantic import Field, model_validator

from planner import Algorithm, AltitudeConfig, APFConfig, PlannerConfig, UAVConfig
from service.schemas.common import AlgorithmName, Flag, Number, StrictModel

__all__ = ["AltitudeSettings", "PlanUAVSettings", "PlannerSettings", "UAVSettings"]

_UAV, _APF, _PLANNER = UAVConfig(), APFConfig(), PlannerConfig()  # defaults come from the planner
_ALTITUDE = AltitudeConfig()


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
        description="Flight altitude above the take-off point, in metres: a flat plan's height "
        "(its waypoints' z and the mission formats' altitude), and the preferred cruise of a "
        "plan at a level on a map with heights when altitude is not given.",
        examples=[30.0],
    )
    can_hover: Flag = Field(
        _UAV.can_hover,
        description="Whether the vehicle may hold still (a multirotor): a plan around moving "
        "obstacles may then wait in place.",
        examples=[True],
    )


class AltitudeSettings(StrictModel):
    """The vehicle's vertical envelope: its cruise band (m above ground), climb and descent.

    A plan with it is at one level in the band (the least flight time
    of a handful tried: the preferred cruise_m, just over the roofs and just under the zones'
    floors near the plans, the band's bottom), over what the level clears by
    vertical_clearance_m and round what reaches it, with vertical legs at the start and goal;
    or, where a higher level meets what a lower one does not (a zone's floor), it changes
    level within the flight, straight up or down, where that takes less time or is the only way.
    """

    min_m: Number = Field(
        _ALTITUDE.min_m, ge=0, le=10_000, description="Lowest cruise level.", examples=[20.0]
    )
    max_m: Number = Field(
        _ALTITUDE.max_m, gt=0, le=10_000, description="Highest cruise level.", examples=[120.0]
    )
    cruise_m: Number | None = Field(
        None,
        ge=0,
        le=10_000,
        description="Preferred cruise level; default 30 m held within [min_m, max_m].",
        examples=[40.0],
    )
    climb_mps: Number = Field(
        _ALTITUDE.climb_mps, gt=0, le=100, description="Climb rate, m/s.", examples=[3.0]
    )
    descent_mps: Number = Field(
        _ALTITUDE.descent_mps, gt=0, le=100, description="Descent rate, m/s.", examples=[1.5]
    )
    vertical_clearance_m: Number = Field(
        _ALTITUDE.vertical_clearance_m,
        ge=0,
        le=1_000,
        description="Height kept above a roof (or below a zone's floor) it flies over (under).",
        examples=[5.0],
    )

    @model_validator(mode="after")
    def _check(self) -> AltitudeSettings:
        if self.min_m > self.max_m:
            raise ValueError(f"altitude: min_m ({self.min_m:g}) must not be above max_m")
        if self.cruise_m is not None and not self.min_m <= self.cruise_m <= self.max_m:
            raise ValueError(f"altitude: cruise_m ({self.cruise_m:g}) must lie in [min_m, max_m]")
        return self


class PlanUAVSettings(UAVSettings):
    """The vehicle of a plan, batch, stream or session; it may give its vertical envelope."""

    altitude: AltitudeSettings | None = Field(
        None,
        description="The vertical envelope: the plan is then at a level (also on a map with "
        "heights, or with a start or goal in the air, with the default envelope and "
        "cruise_altitude_m as its preferred cruise); without, on a map without heights, it is "
        "flat at cruise_altitude_m. With moving obstacles a plan keeps to one level (it does "
        "not change level within the flight): the tracks whose band of heights meets the level "
        "are kept off in time, the take-off climb and the landing descent keep the separation "
        "from those whose band they pass through, waiting on the ground where the climb meets "
        "one (422 no_safe_plan where no wait clears it); a deconflicted plan too (its intents are "
        "moving obstacles). A replanning stream or session, and a "
        "plan among moving obstacles on a map planned as a city (a large one), fly flat in "
        "plan view at the preferred cruise.",
        examples=[{"min_m": 20, "max_m": 60, "cruise_m": 30}],
    )

    @model_validator(mode="after")
    def _one_cruise(self) -> PlanUAVSettings:
        if self.altitude is not None and "cruise_altitude_m" in self.model_fields_set:
            raise ValueError("give altitude.cruise_m or cruise_altitude_m, not both")
        return self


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
    danger_band_weight: Number = Field(
        _PLANNER.danger_band_weight,
        ge=0,
        le=100,
        description=(
            "What a metre flown within the danger distance costs the A* search beyond its "
            "length (0.1: a tenth of a metre more). Higher buys down the share of length "
            "within the danger distance (danger_share) at some length; 0: the potential alone."
        ),
        examples=[_PLANNER.danger_band_weight, 0.0],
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
    climb_weight: Number = Field(
        _PLANNER.levels.climb_weight,
        ge=0,
        le=100,
        description="A plan at a level: how many seconds of flight a second of climbing costs "
        "(1: flight time alone; above 1 weighs the energy of climbing).",
        examples=[1.0],
    )
