"""The settings of the service's capacity: deadlines, threads, queues, caches and open streams.

How much work one process takes on at once and for how long; beyond it a request waits within
its deadline or is answered 503 at once. :class:`service.app.settings.Settings` reads them from
``SKYROUTE_<NAME>``.
"""

from __future__ import annotations

import os

from pydantic import BaseModel, Field

__all__ = ["WorkCapacity"]


def _default_threads() -> int:
    return max(1, os.cpu_count() or 1)


def _default_warm_up_processes() -> int:
    return min(2, os.cpu_count() or 1)


class WorkCapacity(BaseModel):
    """Wall-clock budgets, planning threads and their shares, the queue, caches, streams."""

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
    planning_threads: int = Field(
        default_factory=_default_threads, gt=0, description="Plans that may run at once."
    )
    gc_full_collection_every: int = Field(
        100,
        ge=1,
        le=10_000,
        description="Python's full cyclic collections come this many generation-1 collections "
        "apart (CPython's threshold2; its default is 10): each scans every long-lived object, "
        "the airspace a replica keeps among them, and pauses every request meanwhile.",
    )
    gil_switch_interval_ms: float = Field(
        0.5,
        gt=0,
        le=100,
        description="How long a thread of the service's process may keep Python's interpreter "
        "lock while another waits for it (sys.setswitchinterval; CPython's default is 5 ms): "
        "a suggestion planned in the background held each check of its process up by about "
        "that at every hand-over of the lock.",
    )
    shutdown_grace_s: float = Field(
        5.0,
        ge=0,
        lt=60,
        description="On SIGTERM, how long work in flight may go on before it is cancelled and "
        "answered 503 shutting_down (under Docker's 10 s stop timeout by default).",
    )
    warm_up_processes: int = Field(
        default_factory=_default_warm_up_processes,
        ge=0,
        le=8,
        description="Child processes that compile the planner's kernels at start when numba's "
        "cache lacks them (2, or 1 on one core); 0 compiles them in the server process, which "
        "then cannot stop before the kernel it is compiling is done.",
    )
    cache_bytes: int = Field(
        512 * 1024 * 1024, ge=0, description="Memory budget of the built-map cache (estimated)."
    )
    city_window_bytes: int = Field(
        1024 * 1024 * 1024,
        ge=0,
        description="Memory budget of the fine windows built along routes on city maps, "
        "shared by every city map of a worker (least recently used out).",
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
    stream_deadline_s: float = Field(
        600.0, gt=0, description="Wall-clock budget of one replanning stream or session."
    )
    stream_thread_share: float = Field(
        0.5,
        gt=0,
        le=1,
        description="The share of the planning threads that the steps of all open streams may "
        "use at once (rounded down, at least one thread); plans have the rest.",
    )
    max_streams: int = Field(
        32,
        gt=0,
        description="Replanning streams open at once; beyond, a new stream is answered 503 "
        "overloaded. A stream holds a planning place only while it makes its first plan.",
    )
    ws_idle_timeout_s: float = Field(
        60.0, gt=0, description="A WebSocket session with no message for this long is closed."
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
