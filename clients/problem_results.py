"""Typed problem answers (RFC 9457): the problem, its field errors, a refused intent's suggestion.

A problem carries the service's stable ``code``; a validation problem its ``errors`` (a path
into the request body each); a 409 ``intent_conflict`` the intent to post instead
(:class:`Suggestion`). Members the client does not know yet (a newer service) are kept in
``extra``.

>>> Problem.from_json({"status": 404, "code": "unknown_map", "hint": "register it"}).extra
mappingproxy({'hint': 'register it'})
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from clients.reading import frozen, optional_float
from clients.utm import Volume4D, volumes_of
from clients.waypoints import Waypoint

__all__ = ["FieldError", "Problem", "Suggestion"]


@dataclass(frozen=True)
class FieldError:
    """One validation failure: where (a path into the request body), what, and its kind."""

    field: str
    message: str
    type: str


@dataclass(frozen=True)
class Suggestion:
    """A refused intent's way out (409 ``intent_conflict``): the body to send instead.

    ``body`` is the intent as the service wrote it (waypoints with ``z``, ``departure_at``,
    ``uav``, and ``state`` and ``priority`` as the refused body gave them): sent at once
    (:meth:`SkyrouteClient.post_suggestion <clients.SkyrouteClient.post_suggestion>`) it is
    accepted unless the airspace changed meanwhile. A refused update's suggestion is a change
    of ``intent_id`` (None for a refused creation) with the ``ovn`` the update presented: the
    intent's current one, which a refusal leaves as it was. ``extents`` are the F3548 volumes
    it makes (None on a map without a georeference); ``later_s`` is how much later than the
    refused intent it arrives.

    >>> s = Suggestion.from_json({"body": {"waypoints": [{"x": 1, "y": 2, "z": 30, "t": 0}],
    ...     "departure_at": 100.0}, "extents": None, "reserved_area_time_m2s": 5.0,
    ...     "arrival_at": 160.0, "later_s": 12.0, "planning_ms": 40.0})
    >>> s.waypoints, s.departure_at, s.later_s, s.intent_id, s.ovn
    ((Waypoint(x=1.0, y=2.0, t_s=0.0, z_m=30.0),), 100.0, 12.0, None, None)
    """

    body: Mapping[str, Any]
    extents: tuple[Volume4D, ...] | None
    reserved_area_time_m2s: float
    arrival_at: float
    later_s: float
    planning_ms: float = 0.0
    intent_id: str | None = None

    @property
    def ovn(self) -> str | None:
        """The ovn a refused update's suggestion presents (its body's), None for a creation's."""
        ovn = self.body.get("ovn")
        return None if ovn is None else str(ovn)

    @property
    def waypoints(self) -> tuple[Waypoint, ...]:
        """The suggested path (its body's waypoints), ``t_s`` after its departure."""
        return tuple(Waypoint.from_json(w) for w in self.body.get("waypoints") or ())

    @property
    def departure_at(self) -> float | None:
        """Its departure, UNIX seconds (its body's)."""
        return optional_float(self.body.get("departure_at"))

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Suggestion:
        """Read a problem's ``suggestion``."""
        return cls(
            body=frozen(data["body"]),
            extents=volumes_of(data.get("extents")),
            reserved_area_time_m2s=float(data.get("reserved_area_time_m2s") or 0.0),
            arrival_at=float(data["arrival_at"]),
            later_s=float(data["later_s"]),
            planning_ms=float(data.get("planning_ms") or 0.0),
            intent_id=data.get("intent_id"),
        )


@dataclass(frozen=True)
class Problem:
    """A problem answer (RFC 9457) with the service's stable ``code``.

    The airspace's problems carry more: ``intent_conflict`` the UNIX time the two intents meet
    (``conflict_at``) and a ``suggestion`` (or, when there is none, ``suggestion_reason``, and
    ``suggestion_url`` when it was still planning as the refusal was answered);
    ``stale_ovn`` the intent's ``current_version``.
    """

    status: int
    code: str
    title: str = ""
    detail: str = ""
    type: str = ""
    field: str | None = None
    instance: str | None = None
    obstacle_id: str | None = None
    intent_id: str | None = None
    time_s: float | None = None
    conflict_at: float | None = None
    current_version: int | None = None
    suggestion: Suggestion | None = None
    suggestion_reason: str | None = None
    suggestion_url: str | None = None
    errors: tuple[FieldError, ...] = ()
    extra: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    raw: Mapping[str, Any] = dataclasses.field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Problem:
        """Read a problem+json body; unknown members go to ``extra``."""
        known = {f.name for f in fields(cls)}
        errors = tuple(
            FieldError(str(e.get("field", "")), str(e.get("message", "")), str(e.get("type", "")))
            for e in data.get("errors") or ()
        )
        suggestion = data.get("suggestion")
        version = data.get("current_version")
        return cls(
            status=int(data.get("status", 0)),
            code=str(data.get("code", "unknown")),
            title=str(data.get("title", "")),
            detail=str(data.get("detail", "")),
            type=str(data.get("type", "")),
            field=data.get("field"),
            instance=data.get("instance"),
            obstacle_id=data.get("obstacle_id"),
            intent_id=data.get("intent_id"),
            time_s=optional_float(data.get("time_s")),
            conflict_at=optional_float(data.get("conflict_at")),
            current_version=None if version is None else int(version),
            suggestion=None if suggestion is None else Suggestion.from_json(suggestion),
            suggestion_reason=data.get("suggestion_reason"),
            suggestion_url=data.get("suggestion_url"),
            errors=errors,
            extra=frozen({k: v for k, v in data.items() if k not in known}),
            raw=frozen(data),
        )
