"""The settings of the shared state and the airspace: the store, tenants' quotas, intents.

Where the state lives (SQLite under ``state_dir`` or Redis), how much of it one tenant may
hold, and the uncertainties and budgets an airspace intent is made and refused with.
:class:`service.app.settings.Settings` reads them from ``SKYROUTE_<NAME>``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from pydantic import BaseModel, Field, SecretStr

__all__ = ["AirspaceSettings"]


def _default_state_dir() -> Path:
    return Path(tempfile.gettempdir()) / "skyroute"


class AirspaceSettings(BaseModel):
    """The state store, the tenants' quotas of maps and intents, how intents are made and kept."""

    state_dir: Path = Field(
        default_factory=_default_state_dir,
        description="Folder of the embedded state store (SQLite), shared by every worker "
        "process of one machine; unused when redis_url is set.",
    )
    redis_url: SecretStr | None = Field(
        None, description="redis://host:port/db of the state store shared by many replicas."
    )
    max_maps_per_tenant: int = Field(
        1_000,
        gt=0,
        description="Most maps one tenant (API key) may have registered in the state store "
        "(POST /v1/maps, and every inline map of a request); beyond, 507 too_many_maps until "
        "an idle one expires.",
    )
    max_intents_per_tenant: int = Field(
        2_000,
        gt=0,
        description="Most airspace intents one tenant may have active, on every map; beyond, "
        "507 too_many_intents until one expires or is released.",
    )
    map_idle_expiry_s: float = Field(
        7 * 86_400.0,
        gt=0,
        description="A registered map nobody used (registered, planned on or read by id) for "
        "this long is removed from the state store when the next map is registered, unless "
        "an intent on it is still active.",
    )
    intent_margin_s: float = Field(
        30.0, ge=0, description="How long an airspace intent stays active after its arrival."
    )
    intent_max_ahead_s: float = Field(
        7 * 86_400.0,
        gt=0,
        le=366 * 86_400.0,
        description="How far ahead of now an airspace intent may depart, seconds.",
    )
    public_url: str | None = Field(
        None,
        pattern=r"^https?://[^/?#\s]+(/[^?#\s]*)?$",
        description="The absolute URL clients reach the service at (scheme, host and any path "
        "prefix, e.g. behind a proxy): F3548's uss_base_url of an intent is its map's airspace "
        "under it. Unset: the base URL each request was addressed to.",
    )
    intent_position_uncertainty_m: float = Field(
        2.0,
        ge=0,
        le=1_000,
        description="How far a UAV may stray from its path, metres: the volumes made from an "
        "intent's waypoints are its path buffered by radius, safety distance and this.",
    )
    intent_vertical_uncertainty_m: float = Field(
        5.0,
        ge=0,
        le=1_000,
        description="How far a UAV may stray from its height, metres: a volume's altitude band "
        "is its path's heights widened by this (floored at the ground).",
    )
    intent_time_uncertainty_s: float = Field(
        5.0,
        ge=0,
        le=3_600,
        description="How early or late a UAV may be, seconds: a volume's time window is its "
        "stretch of the path's widened by this.",
    )
    intent_suggestion_share: float = Field(
        0.25,
        gt=0,
        le=1,
        description="A process plans one refused intent's suggestion at a time; while refusals "
        "are turned away from it (answered at once with suggestion null, the reason saying so), "
        "suggestions take at most this share of its time (a run is followed by a rest).",
    )
    intent_suggestion_deadline_s: float = Field(
        10.0,
        gt=0,
        le=600,
        description="Wall-clock budget of an intent's refusal from its arrival: the 409 "
        "intent_conflict carries a suggestion (the mission planned to clear the airspace) "
        "only if it is found by then, else suggestion null with the reason (the default is "
        "planning_deadline_s's).",
    )
    intent_suggestion_keep_s: float = Field(
        300.0,
        ge=1,
        le=86_400,
        description="A refusal answered while its suggestion still planned (another intent "
        "check arrived meanwhile) says where to GET it (suggestion_url); the suggestion is "
        "kept in the state store this long after it is planned, for any replica to hand out.",
    )
    geofence_near_m: float = Field(
        100.0,
        ge=0,
        le=100_000,
        description="A no-fly zone a plan passes within this many metres of (in its heights, "
        "while the zone holds) goes into its QGroundControl .plan's geofence.",
    )
    zone_conditional_weight: float = Field(
        1.0,
        ge=0,
        le=1e6,
        description="A zone file's CONDITIONAL zone is a soft zone of this weight: what a "
        "metre flown inside it costs besides the metre itself (1: each metre counts as 2).",
    )
    zone_no_restriction_weight: float = Field(
        0.0,
        ge=0,
        le=1e6,
        description="A zone file's NO_RESTRICTION zone is a soft zone of this weight (0, the "
        "default: kept and named in the map's file_zones, costing nothing).",
    )
    fleet_horizontal_separation_m: float = Field(
        0.0,
        ge=0,
        le=10_000,
        description="Least distance in plan view between two UAVs of a fleet (and the intents "
        "it is planned around) whose height bands are near; 0 (the default): both radii plus "
        "the larger safety distance, as a fleet keeps them anyway.",
    )
    fleet_vertical_separation_m: float = Field(
        5.0,
        ge=0,
        le=1_000,
        description="Two motions of a fleet whose height bands (each its cruise height "
        "widened by intent_vertical_uncertainty_m, as its volumes take it) are at least this "
        "far apart never conflict; nearer (or overlapping) they keep the horizontal "
        "separation. 5 m: adjacent cruise levels 15 m apart are clear, one height is not.",
    )
    fleet_level_step_m: float = Field(
        0.0,
        ge=0,
        le=1_000,
        description="With a positive step, a fleet's mission whose solo plan conflicts first "
        "tries the cruise levels this far apart within its uav.altitude band (else the default "
        "envelope, 20-120 m), nearest first, and flies its solo plan at one where it is clear "
        "(method level); 0 (the default): it keeps its height and is planned around the "
        "others or delayed, as before. 15 m is the airspace suggestions' step.",
    )
