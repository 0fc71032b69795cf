"""An intent made from what was sent: its volumes from waypoints or extents, a new id and OVN.

Waypoints are checked against the map (:mod:`service.flows.positions`), their departure at
most ``intent_max_ahead_s`` ahead, and made into tight volumes (:func:`service.utm.volumes_of_path`
with the settings' uncertainties), holding at the last waypoint for ``intent_margin_s``;
a waypoint without ``z`` is at the vehicle's cruise height. Extents are checked and converted
by :mod:`service.flows.utm_wire`. Ids are UUIDv4 strings with hyphens (F3548 EntityID); an OVN
is random and new on every change.
"""

from __future__ import annotations

import secrets
import uuid
from dataclasses import dataclass

import numpy as np

from service.app.runtime import Runtime
from service.flows.intent_documents import IntentPath, StoredIntent
from service.flows.positions import local_positions
from service.flows.utm_wire import ExtentLimits, volume_settings, volumes_from_wire
from service.maps.cache import MapEntry
from service.problems.errors import DepartureTooFarError
from service.schemas.airspace import TimedPoint
from service.schemas.tuning import UAVSettings
from service.schemas.utm import Volume4D
from service.utm import Volume, reserved_area_time, volumes_of_path

__all__ = ["Flight", "SentFlight", "flight_of", "new_intent_id", "new_ovn"]


def new_intent_id() -> str:
    """A new intent id: a UUIDv4 with hyphens."""
    return str(uuid.uuid4())


def new_ovn() -> str:
    """A new opaque version number: 48 hex digits (F3548 asks 16 to 128 characters).

    Hex, not URL-safe base64: an ovn that began with "-" was read as an option by
    every command line that passes it (`skyroute intents delete ... --ovn -x...`).
    """
    return secrets.token_hex(24)


@dataclass(frozen=True)
class Flight:
    """What an intent occupies: its volumes, when it departs, the path it came as (if any).

    ``reserved_m2s`` is its volumes' area x time (m^2 s).
    """

    volumes: tuple[Volume, ...]
    departure_at: float
    path: IntentPath | None
    reserved_m2s: float

    @property
    def expires_at(self) -> float:
        """Its last volume's end, UNIX seconds."""
        return max(volume.end_s for volume in self.volumes)

    def new_intent(self, owner: str, state: str = "Accepted", priority: int = 0) -> StoredIntent:
        """A new intent of ``owner`` that takes this flight: a new id and OVN, version 1."""
        return StoredIntent(
            intent_id=new_intent_id(),
            owner=owner,
            departure_at=self.departure_at,
            expires_at=self.expires_at,
            volumes=self.volumes,
            path=self.path,
            state=state,
            priority=priority,
            ovn=new_ovn(),
            reserved_m2s=self.reserved_m2s,
        )


@dataclass(frozen=True)
class SentFlight:
    """The flight part of a body: waypoints (with the vehicle and departure) or extents."""

    waypoints: list[TimedPoint] | None
    extents: list[Volume4D] | None
    uav: UAVSettings
    departure_at: float | None


def _departure(runtime: Runtime, departure_at: float | None, now_s: float) -> float:
    """The path's departure (UNIX seconds), refused when too far ahead."""
    departure = departure_at if departure_at is not None else now_s
    limit_s = runtime.settings.intent_max_ahead_s
    if departure - now_s > limit_s:
        raise DepartureTooFarError(
            f"the intent departs {departure - now_s:.3g} s from now, later than the "
            f"{limit_s:g} s ahead the service accepts",
            field="departure_at",
        )
    return departure


def _path(runtime: Runtime, entry: MapEntry, sent: SentFlight) -> IntentPath:
    waypoints = sent.waypoints or []
    positions = np.array([(p.x, p.y) for p in waypoints], dtype=float)
    margin = runtime.settings.track_extent_margin_m
    points = local_positions(entry, positions, margin, lambda index: f"waypoints[{index}]")
    cruise = sent.uav.cruise_altitude_m
    return IntentPath(
        radius_m=sent.uav.radius_m,
        safety_distance_m=sent.uav.safety_distance_m,
        times_s=tuple(float(p.t) for p in waypoints),
        points_m=tuple((float(x), float(y)) for x, y in points),
        heights_m=tuple(float(cruise if p.z is None else p.z) for p in waypoints),
    )


def flight_of(runtime: Runtime, entry: MapEntry, sent: SentFlight, now_s: float) -> Flight:
    """The flight a body sends, every position, time and limit checked first."""
    settings = runtime.settings
    if sent.extents is not None:
        limits = ExtentLimits(settings.track_extent_margin_m, now_s, settings.intent_max_ahead_s)
        volumes = volumes_from_wire(entry, sent.extents, limits)
        departure = min(volume.start_s for volume in volumes)
        return Flight(volumes, departure, None, reserved_area_time(volumes))
    departure = _departure(runtime, sent.departure_at, now_s)
    path = _path(runtime, entry, sent)
    hold_until = departure + path.times_s[-1] + settings.intent_margin_s
    volumes = volumes_of_path(path.flown(departure, hold_until), volume_settings(settings))
    return Flight(volumes, departure, path, reserved_area_time(volumes))
