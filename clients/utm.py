"""ASTM F3548-21 shapes as the client's frozen dataclasses: 4D volumes and operational intents.

The names follow F3548 (and the service's wire), the units are in the attribute names:
positions are WGS84 degrees (:class:`LatLng`), altitudes W84 metres, radii metres, and times
timezone-aware UTC :class:`~datetime.datetime` values (RFC 3339 ending in ``Z`` on the wire;
``start_s``/``end_s`` give UNIX seconds). :meth:`Volume4D.to_json` writes what
:meth:`Volume4D.from_json` reads, so a volume read from one answer can be sent in a request.

>>> volume = Volume4D.from_json({"volume": {
...     "outline_circle": {"center": {"lng": 9.99, "lat": 53.55},
...                        "radius": {"value": 25.0, "units": "M"}},
...     "altitude_lower": {"value": 40.0, "reference": "W84", "units": "M"},
...     "altitude_upper": {"value": 80.0, "reference": "W84", "units": "M"}},
...     "time_start": {"value": "2027-01-15T08:30:00Z", "format": "RFC3339"},
...     "time_end": {"value": "2027-01-15T08:31:00.5Z", "format": "RFC3339"}})
>>> volume.circle, volume.end_s - volume.start_s
(Circle(center=LatLng(lng=9.99, lat=53.55), radius_m=25.0), 60.5)
>>> volume.to_json()["time_end"]
{'value': '2027-01-15T08:31:00.500000Z', 'format': 'RFC3339'}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from enum import StrEnum
from typing import Any

__all__ = [
    "Circle",
    "LatLng",
    "OperationalIntent",
    "OperationalIntentReference",
    "State",
    "Volume4D",
    "parse_time",
    "time_json",
    "volumes_of",
]


class State(StrEnum):
    """F3548's states of an operational intent (ending one is deleting it)."""

    ACCEPTED = "Accepted"
    ACTIVATED = "Activated"
    NONCONFORMING = "Nonconforming"
    CONTINGENT = "Contingent"


def parse_time(data: Mapping[str, Any]) -> datetime:
    """An F3548 ``Time`` (``{"value": RFC 3339, "format": "RFC3339"}``) as a UTC datetime.

    >>> parse_time({"value": "2027-01-15T08:30:00.25Z", "format": "RFC3339"}).timestamp()
    1800001800.25
    """
    moment = datetime.fromisoformat(str(data["value"]))
    return moment.replace(tzinfo=UTC) if moment.tzinfo is None else moment.astimezone(UTC)


def time_json(moment: datetime) -> dict[str, str]:
    """A moment as F3548's ``Time``, to the microsecond, in UTC with ``Z``.

    >>> time_json(datetime(2027, 1, 15, 8, 30, tzinfo=UTC))
    {'value': '2027-01-15T08:30:00.000000Z', 'format': 'RFC3339'}
    """
    utc = moment.astimezone(UTC).replace(tzinfo=None)
    return {"value": utc.isoformat(timespec="microseconds") + "Z", "format": "RFC3339"}


def _altitude(data: Mapping[str, Any] | None) -> float | None:
    return None if data is None else float(data["value"])


def _altitude_json(value_m: float) -> dict[str, Any]:
    return {"value": value_m, "reference": "W84", "units": "M"}


@dataclass(frozen=True)
class LatLng:
    """A point on the earth, WGS84 degrees."""

    lng: float
    lat: float

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> LatLng:
        """Read ``{"lng", "lat"}``."""
        return cls(float(data["lng"]), float(data["lat"]))

    def to_json(self) -> dict[str, float]:
        """``{"lng", "lat"}``."""
        return {"lng": self.lng, "lat": self.lat}


@dataclass(frozen=True)
class Circle:
    """A circular outline: its centre and its radius along the ground, metres."""

    center: LatLng
    radius_m: float


@dataclass(frozen=True)
class Volume4D:
    """An outline (a polygon's ``vertices`` or a ``circle``) between two altitudes, over a time.

    Exactly one of ``vertices`` (non-empty, not closed) and ``circle``. Altitudes are W84
    metres; a bound the service left open (a query's area) is None.
    """

    vertices: tuple[LatLng, ...] = ()
    circle: Circle | None = None
    altitude_lower_m: float | None = None
    altitude_upper_m: float | None = None
    time_start: datetime | None = None
    time_end: datetime | None = None

    def __post_init__(self) -> None:
        if bool(self.vertices) == (self.circle is not None):
            raise ValueError("a Volume4D has exactly one of vertices and circle")

    @property
    def start_s(self) -> float:
        """Its start, UNIX seconds (``-inf`` when open)."""
        return -float("inf") if self.time_start is None else self.time_start.timestamp()

    @property
    def end_s(self) -> float:
        """Its end, UNIX seconds (``inf`` when open)."""
        return float("inf") if self.time_end is None else self.time_end.timestamp()

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Volume4D:
        """Read F3548's ``Volume4D``."""
        volume = data["volume"]
        circle = volume.get("outline_circle")
        polygon = volume.get("outline_polygon")
        return cls(
            vertices=tuple(LatLng.from_json(v) for v in (polygon or {}).get("vertices", ())),
            circle=None
            if circle is None
            else Circle(LatLng.from_json(circle["center"]), float(circle["radius"]["value"])),
            altitude_lower_m=_altitude(volume.get("altitude_lower")),
            altitude_upper_m=_altitude(volume.get("altitude_upper")),
            time_start=None if data.get("time_start") is None else parse_time(data["time_start"]),
            time_end=None if data.get("time_end") is None else parse_time(data["time_end"]),
        )

    def to_json(self) -> dict[str, Any]:
        """F3548's ``Volume4D``, leaving out the open bounds."""
        volume: dict[str, Any] = {}
        if self.circle is not None:
            radius = {"value": self.circle.radius_m, "units": "M"}
            volume["outline_circle"] = {"center": self.circle.center.to_json(), "radius": radius}
        else:
            volume["outline_polygon"] = {"vertices": [v.to_json() for v in self.vertices]}
        if self.altitude_lower_m is not None:
            volume["altitude_lower"] = _altitude_json(self.altitude_lower_m)
        if self.altitude_upper_m is not None:
            volume["altitude_upper"] = _altitude_json(self.altitude_upper_m)
        data: dict[str, Any] = {"volume": volume}
        if self.time_start is not None:
            data["time_start"] = time_json(self.time_start)
        if self.time_end is not None:
            data["time_end"] = time_json(self.time_end)
        return data


def volumes_of(data: Sequence[Mapping[str, Any]] | None) -> tuple[Volume4D, ...] | None:
    """A list of Volume4D, or None where the service sent null (a map without georeference)."""
    return None if data is None else tuple(Volume4D.from_json(v) for v in data)


@dataclass(frozen=True)
class OperationalIntentReference:
    """What F3548's DSS keeps of an intent: its id, owner, version, state and OVN, its span.

    ``uss_base_url`` is the absolute URL of the map's airspace in skyroute, ``subscription_id``
    the nil UUID.
    """

    id: str
    manager: str
    version: int
    state: State
    ovn: str
    time_start: datetime
    time_end: datetime
    uss_availability: str
    uss_base_url: str
    subscription_id: str

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> OperationalIntentReference:
        """Read F3548's ``OperationalIntentReference``."""
        return cls(
            id=str(data["id"]),
            manager=str(data["manager"]),
            version=int(data["version"]),
            state=State(data["state"]),
            ovn=str(data["ovn"]),
            time_start=parse_time(data["time_start"]),
            time_end=parse_time(data["time_end"]),
            uss_availability=str(data.get("uss_availability", "Normal")),
            uss_base_url=str(data.get("uss_base_url", "")),
            subscription_id=str(data.get("subscription_id", "")),
        )


@dataclass(frozen=True)
class OperationalIntent:
    """F3548's ``{reference, details}``: the reference, the volumes and the priority.

    ``volumes`` are empty while Contingent; ``off_nominal_volumes`` are where it may be while
    Nonconforming or Contingent.
    """

    reference: OperationalIntentReference
    volumes: tuple[Volume4D, ...]
    off_nominal_volumes: tuple[Volume4D, ...]
    priority: int

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> OperationalIntent:
        """Read F3548's ``OperationalIntent``."""
        details = data["details"]
        return cls(
            reference=OperationalIntentReference.from_json(data["reference"]),
            volumes=volumes_of(details.get("volumes") or []) or (),
            off_nominal_volumes=volumes_of(details.get("off_nominal_volumes") or []) or (),
            priority=int(details.get("priority", 0)),
        )
