"""The closed loop's settings and typed events: its clock and limits, each plan, progress, the end.

:func:`planner.replan.loop.simulate` yields these and :class:`planner.replan.session.ReplanSession`
returns them; the service turns them into its stream's events.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.core.timed_path import TimedPath
from planner.core.types import FlightLevel, PlanResult, Separation
from planner.replan.step import ReplanReason

__all__ = [
    "DoneEvent",
    "Event",
    "FlightMetrics",
    "PlanEvent",
    "ProgressEvent",
    "ReplanEvent",
    "SimulationConfig",
]

_OBSERVE = ("history", "full", "snapshot")


@dataclass(frozen=True)
class SimulationConfig:
    """The loop's clock and limits: step, look-ahead, what is seen, and bounds.

    ``progress_every`` steps a :class:`ProgressEvent` is sent (0: never). Without a safe first
    plan a vehicle that can hover waits at its start and retries for ``wait_for_plan_s``.
    With ``observe="history"`` every predicted obstacle is ``prediction_margin_m`` wider than
    it is: the prediction is a guess, so the plan keeps that much more from it (where that
    leaves no plan, the fix is made without the margin).
    """

    dt_s: float = 0.5
    horizon_s: float = 30.0
    observe: str = "history"
    max_steps: int = 4000
    progress_every: int = 10
    wait_for_plan_s: float = 10.0
    prediction_margin_m: float = 1.0

    def __post_init__(self) -> None:
        if self.observe not in _OBSERVE:
            raise ValueError(f"observe must be one of {_OBSERVE}, got {self.observe!r}")
        if not (self.dt_s > 0 and self.horizon_s > 0 and self.max_steps > 0):
            raise ValueError("dt_s, horizon_s and max_steps must be positive")


@dataclass(frozen=True)
class PlanEvent:
    """The first plan (times on the simulation's clock)."""

    plan: PlanResult


@dataclass(frozen=True)
class ReplanEvent:
    """A new plan from the current position and time, and why."""

    plan: PlanResult
    reason: ReplanReason


@dataclass(frozen=True)
class ProgressEvent:
    """Where the vehicle is at a step."""

    step: int
    time_s: float
    position: tuple[float, float]


@dataclass(frozen=True)
class FlightMetrics:
    """Figures of the flown path against the true tracks (exact).

    ``collisions`` counts obstacles it came closer to than the sum of the radii;
    ``separation_losses`` those closer than the required separation. ``step_ms`` is the wall
    time of each step's decision (observe, predict, check, and any replan tried, which
    ``replanned`` marks), ``step_cpu_ms`` the thread's CPU time of the same (what it costs,
    without the waits of a shared machine).
    """

    length_m: float
    min_clearance_m: float
    min_separation_m: float
    separations: tuple[Separation, ...]
    replans: int
    arrival_s: float | None
    collisions: int
    separation_losses: int
    steps: int
    step_ms: tuple[float, ...] = ()
    replanned: tuple[bool, ...] = ()
    step_cpu_ms: tuple[float, ...] = ()


@dataclass(frozen=True)
class DoneEvent:
    """How the flight ended, the flown path and its figures.

    ``level`` is the flown path's height profile (a flight at a level,
    :class:`planner.replan.levels.LevelReplanner`: one height per waypoint, its climb and
    descent, its 3D clearance); None for a flat flight.
    """

    status: str
    path: TimedPath
    metrics: FlightMetrics
    detail: str = ""
    level: FlightLevel | None = None


Event = PlanEvent | ReplanEvent | ProgressEvent | DoneEvent
