"""The settings that bound one request: its map's size, its body, its batch and its tracks.

Every limit here is checked before any work starts (a request over one is answered at once);
:class:`service.app.settings.Settings` reads them from ``SKYROUTE_<NAME>``.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

__all__ = ["RequestLimits"]


class RequestLimits(BaseModel):
    """How large a map, a body, a batch or a set of moving obstacles may be, and how slow a body."""

    max_cells: int = Field(4_000_000, gt=0, description="Largest grid (rows x cols) of a map.")
    max_edge_cells: int = Field(
        4_000_000,
        gt=0,
        description="Most grid cells the obstacles' edges (cut to the map) may cross: the "
        "rasterising work, bounded before it starts.",
    )
    max_obstacles: int = Field(20_000, gt=0, description="Most obstacles in one map.")
    max_vertices: int = Field(1_000_000, gt=0, description="Most polygon vertices in one map.")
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
    max_batch_size: int = Field(100, gt=0, description="Most start/goal pairs in one batch.")
    max_tracks: int = Field(100, gt=0, description="Most moving obstacles in one request.")
    max_track_samples: int = Field(1_000, gt=0, description="Most samples in one track.")
    max_track_speed_mps: float = Field(
        150.0, gt=0, description="Fastest a moving obstacle may move, metres per second."
    )
    max_published_zones: int = Field(
        100,
        gt=0,
        description="Most zones a replanning stream's published_zones may give (a session takes "
        "them one message at a time).",
    )
    track_extent_margin_m: float = Field(
        1_000.0,
        ge=0,
        description="How far outside the map a track sample or an intent's waypoint may lie, "
        "metres.",
    )
    max_body_bytes: int = Field(8 * 1024 * 1024, gt=0, description="Largest request body.")
    max_map_body_bytes: int = Field(
        256 * 1024 * 1024,
        gt=0,
        description="Largest body of POST /v1/maps (a city), after gzip decompression; every "
        "other route keeps max_body_bytes.",
    )
    body_read_timeout_s: float = Field(
        5.0,
        gt=0,
        description="How long a planning request's body may take to arrive after its headers; "
        "past it the answer is 408 body_timeout. Until its body has arrived a request holds no "
        "planning place.",
    )
    map_body_read_timeout_s: float = Field(
        120.0, gt=0, description="How long the body of POST /v1/maps may take to arrive."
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
    max_pending_map_bodies: int = Field(
        2,
        gt=0,
        description="POST /v1/maps bodies arriving at once (each up to max_map_body_bytes); "
        "beyond, 503 overloaded at the headers.",
    )
