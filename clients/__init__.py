"""The Python client of skyroute (sync and async over one base); the CLI lives in ``clients.cli``.

Importing ``clients`` needs only httpx: it never imports the service or the planner, so a fleet
system can depend on the client alone. The names below load on first use (PEP 562), so that
``clients.cli`` can answer ``skyroute --help`` without importing httpx.

>>> import clients
>>> clients.Waypoint(3.0, 4.0, 1.25).to_json()
{'x': 3.0, 'y': 4.0, 't': 1.25}
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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
    from clients.fleet_results import FleetItem, FleetResult, Reservation
    from clients.intent_results import Airspace, Intent, IntentConflict, ReservedAirspace
    from clients.map_results import MapDocument, MapSummary
    from clients.problem_results import Problem, Suggestion
    from clients.results import Baseline, BatchItem, BatchResult, Metrics, Plan
    from clients.sync import SkyrouteClient
    from clients.utm import Circle, LatLng, OperationalIntent, State, Volume4D
    from clients.waypoints import Waypoint

__all__ = [
    "Airspace",
    "AsyncSkyrouteClient",
    "Baseline",
    "BatchItem",
    "BatchResult",
    "Circle",
    "ConnectError",
    "Export",
    "FleetItem",
    "FleetResult",
    "Intent",
    "IntentConflict",
    "LatLng",
    "MapDocument",
    "MapSummary",
    "Metrics",
    "Mission",
    "OperationalIntent",
    "Plan",
    "Problem",
    "ProblemError",
    "RequestTimeoutError",
    "Reservation",
    "ReservedAirspace",
    "ResponseError",
    "SkyrouteError",
    "SkyrouteClient",
    "State",
    "Suggestion",
    "TransportError",
    "Volume4D",
    "Waypoint",
]

_HOMES = {
    "clients.aio": ("AsyncSkyrouteClient",),
    "clients.errors": (
        "ConnectError",
        "ProblemError",
        "RequestTimeoutError",
        "ResponseError",
        "SkyrouteError",
        "TransportError",
    ),
    "clients.exports": ("Export",),
    "clients.fleet_calls": ("Mission",),
    "clients.fleet_results": ("FleetItem", "FleetResult", "Reservation"),
    "clients.intent_results": ("Airspace", "Intent", "IntentConflict", "ReservedAirspace"),
    "clients.map_results": ("MapDocument", "MapSummary"),
    "clients.problem_results": ("Problem", "Suggestion"),
    "clients.results": ("Baseline", "BatchItem", "BatchResult", "Metrics", "Plan"),
    "clients.sync": ("SkyrouteClient",),
    "clients.utm": ("Circle", "LatLng", "OperationalIntent", "State", "Volume4D"),
    "clients.waypoints": ("Waypoint",),
}
_MODULE_OF = {name: module for module, names in _HOMES.items() for name in names}


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use and keep the name here."""
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'clients' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
