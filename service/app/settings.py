"""The service's settings: limits, deadline, cache, API keys, state store (``SKYROUTE_*``)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Annotated

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from service.app.api_keys import NamedKey, parse_keys

__all__ = ["Settings"]


def _default_threads() -> int:
    return max(1, os.cpu_count() or 1)


def _default_warm_up_processes() -> int:
    return min(2, os.cpu_count() or 1)


def _default_state_dir() -> Path:
    return Path(tempfile.gettempdir()) / "skyroute"


class Settings(BaseSettings):
    """Every tunable of the service; each field is read from ``SKYROUTE_<NAME>`` if set.

    Limits are enforced before any work starts. ``api_keys`` is comma-separated in the
    environment, each entry ``name:key`` (``SKYROUTE_API_KEYS=ops:k3y1,partner:k3y2``) or a
    bare key (``SKYROUTE_API_KEYS=key1,key2``, named ``key-1``, ``key-2`` by position); each
    name is a tenant that owns the airspace intents its key creates, and it is what logs and
    metrics show (:mod:`service.app.api_keys`). When empty, authentication is off and every
    request is the one tenant ``anonymous``. A settings error never shows the values given.

    >>> [k.name for k in Settings(api_keys="ops:a, b").api_keys]
    ['ops', 'key-2']
    >>> Settings(api_keys="ops:a, b").api_keys[1].key.get_secret_value()
    'b'
    >>> Settings().auth_enabled
    False
    """

    model_config = SettingsConfigDict(
        env_prefix="SKYROUTE_", frozen=True, extra="ignore", hide_input_in_errors=True
    )

    max_cells: int = Field(4_000_000, gt=0, description="Largest grid (rows x cols) of a map.")
    max_edge_cells: int = Field(
        4_000_000,
        gt=0,
        description="Most grid cells the obstacles' edges (cut to the map) may cross: the "
        "rasterising work, bounded before it starts.",
    )
    max_obstacles: int = Field(20_000, gt=0, description="Most obstacles in one map.")
    max_city_side_m: float = Field(
        20_000.0,
        ge=0,
        description="Widest side of a city map: a map whose grid is over max_cells is a city "
        "(no fine grid of the whole; fine windows along each route) up to this side; 0 turns "
        "cities off.",
    )
    max_city_obstacles: int = Field(500_000, gt=0, description="Most obstacles in a city map.")
    max_city_vertices: int = Field(
        20_000_000, gt=0, description="Most polygon vertices in a city map."
    )
    city_window_bytes: int = Field(
        1024 * 1024 * 1024,
        ge=0,
        description="Memory budget of the fine windows built along routes on city maps, "
        "shared by every city map of a worker (least recently used out).",
    )
    max_vertices: int = Field(1_000_000, gt=0, description="Most polygon vertices in one map.")
    max_batch_size: int = Field(100, gt=0, description="Most start/goal pairs in one batch.")
    max_body_bytes: int = Field(8 * 1024 * 1024, gt=0, description="Largest request body.")
    max_map_body_bytes: int = Field(
        256 * 1024 * 1024,
        gt=0,
        description="Largest body of POST /v1/maps (a city), after gzip decompression; every "
        "other route keeps max_body_bytes.",
    )
    map_body_read_timeout_s: float = Field(
        120.0, gt=0, description="How long the body of POST /v1/maps may take to arrive."
    )
    max_pending_map_bodies: int = Field(
        2,
        gt=0,
        description="POST /v1/maps bodies arriving at once (each up to max_map_body_bytes); "
        "beyond, 503 overloaded at the headers.",
    )
    planning_deadline_s: float = Field(
        10.0,
        gt=0,
        description="Wall-clock budget of one request from the moment its body has arrived: "
        "validating a large body, waiting for a thread, "
        "map building, the main plan and baselines, or a whole batch.",
    )
    planning_queue: int = Field(
        8,
        ge=0,
        description="Requests that may wait for a planning thread; beyond the running and "
        "waiting ones a request is answered 503 overloaded at once.",
    )
    shutdown_grace_s: float = Field(
        5.0,
        ge=0,
        lt=60,
        description="On SIGTERM, how long work in flight may go on before it is cancelled and "
        "answered 503 shutting_down (under Docker's 10 s stop timeout by default).",
    )
    cache_bytes: int = Field(
        512 * 1024 * 1024, ge=0, description="Memory budget of the built-map cache (estimated)."
    )
    planning_threads: int = Field(
        default_factory=_default_threads, gt=0, description="Plans that may run at once."
    )
    warm_up_processes: int = Field(
        default_factory=_default_warm_up_processes,
        ge=0,
        le=8,
        description="Child processes that compile the planner's kernels at start when numba's "
        "cache lacks them (2, or 1 on one core); 0 compiles them in the server process, which "
        "then cannot stop before the kernel it is compiling is done.",
    )
    api_keys: Annotated[tuple[NamedKey, ...], NoDecode] = Field(
        (),
        description="Accepted API keys, each a named tenant ('name:key' or a bare key, named "
        "key-<position>); empty means no authentication.",
    )
    demo_map: bool = Field(True, description="Register the built-in demo district as 'demo'.")
    state_dir: Path = Field(
        default_factory=_default_state_dir,
        description="Folder of the embedded state store (SQLite), shared by every worker "
        "process of one machine; unused when redis_url is set.",
    )
    redis_url: SecretStr | None = Field(
        None, description="redis://host:port/db of the state store shared by many replicas."
    )
    fleet_deadline_s: float = Field(
        120.0, gt=0, description="Wall-clock budget of one fleet plan (every mission)."
    )
    fleet_mission_budget_s: float = Field(
        2.5,
        gt=0,
        description="Wall-clock budget of one mission of a fleet (its solo plan and its plan "
        "around the others); a mission over it fails alone with planning_timeout. With reserve, "
        "of its solo plan, of its clearing's first plan and of its replans together (a replan "
        "out of time gives way to a plan made before, departing later).",
    )
    fleet_thread_share: float = Field(
        0.5,
        gt=0,
        le=1,
        description="The share of the planning threads that fleet plans may use at once (rounded "
        "down, at least one thread); a fleet beyond it waits (within its deadline), and plans "
        "have the rest.",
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
    max_tracks: int = Field(100, gt=0, description="Most moving obstacles in one request.")
    max_track_samples: int = Field(1_000, gt=0, description="Most samples in one track.")
    max_track_speed_mps: float = Field(
        150.0, gt=0, description="Fastest a moving obstacle may move, metres per second."
    )
    track_extent_margin_m: float = Field(
        1_000.0,
        ge=0,
        description="How far outside the map a track sample or an intent's waypoint may lie, "
        "metres.",
    )
    geofence_near_m: float = Field(
        100.0,
        ge=0,
        le=100_000,
        description="A no-fly zone a plan passes within this many metres of (in its heights, "
        "while the zone holds) goes into its QGroundControl .plan's geofence.",
    )
    stream_deadline_s: float = Field(
        600.0, gt=0, description="Wall-clock budget of one replanning stream or session."
    )
    ws_idle_timeout_s: float = Field(
        60.0, gt=0, description="A WebSocket session with no message for this long is closed."
    )
    body_read_timeout_s: float = Field(
        5.0,
        gt=0,
        description="How long a planning request's body may take to arrive after its headers; "
        "past it the answer is 408 body_timeout. Until its body has arrived a request holds no "
        "planning place.",
    )
    max_pending_bodies: int = Field(
        32,
        gt=0,
        description="Planning requests whose bodies may be arriving at once (each buffers up to "
        "max_body_bytes); beyond, 503 overloaded at the headers.",
    )
    max_pending_bodies_per_client: int = Field(
        4,
        gt=0,
        description="Of those, how many one client (its remote address) may have; beyond, "
        "429 too_many_requests at the headers.",
    )
    max_streams: int = Field(
        32,
        gt=0,
        description="Replanning streams open at once; beyond, a new stream is answered 503 "
        "overloaded. A stream holds a planning place only while it makes its first plan.",
    )
    max_subscriptions: int = Field(
        64,
        gt=0,
        description="Airspace subscription streams open at once (POST /v1/airspace/{map_id}/"
        "subscriptions/stream); beyond, a new one is answered 503 overloaded. A subscription "
        "holds no planning place.",
    )
    subscription_poll_s: float = Field(
        0.25,
        gt=0,
        le=60,
        description="How often an airspace subscription reads its map's change log, seconds "
        "(the longest a change waits before its event leaves).",
    )
    stream_thread_share: float = Field(
        0.5,
        gt=0,
        le=1,
        description="The share of the planning threads that the steps of all open streams may "
        "use at once (rounded down, at least one thread); plans have the rest.",
    )

    @field_validator("api_keys", mode="before")
    @classmethod
    def _named_keys(cls, value: object) -> object:
        if isinstance(value, str | list | tuple):
            return parse_keys(value)
        return value

    @property
    def auth_enabled(self) -> bool:
        """Whether ``/v1`` calls need an API key."""
        return bool(self.api_keys)
