"""The Python client of skyroute (sync and async over one base); the CLI lives in ``clients.cli``.

Importing ``clients`` needs only httpx: it never imports the service or the planner, so a fleet
system can depend on the client alone.
"""

from clients.aio import AsyncSkyrouteClient
from clients.errors import (
    ConnectError,
    ProblemError,
    RequestTimeoutError,
    ResponseError,
    SkyrouteError,
    TransportError,
)
from clients.exports import Export
from clients.fleet_calls import Mission
from clients.fleet_results import FleetItem, FleetResult, Intent
from clients.map_results import MapDocument, MapSummary
from clients.results import (
    Baseline,
    BatchItem,
    BatchResult,
    Metrics,
    Plan,
    Problem,
    Waypoint,
)
from clients.sync import SkyrouteClient

__all__ = [
    "AsyncSkyrouteClient",
    "Baseline",
    "BatchItem",
    "BatchResult",
    "ConnectError",
    "Export",
    "FleetItem",
    "FleetResult",
    "Intent",
    "MapDocument",
    "MapSummary",
    "Metrics",
    "Mission",
    "Plan",
    "Problem",
    "ProblemError",
    "RequestTimeoutError",
    "ResponseError",
    "SkyrouteError",
    "SkyrouteClient",
    "TransportError",
    "Waypoint",
]
