"""When a zone holds: its active periods, and the terms of one flight that decide it (s).

A zone published as a circle keeps it (:class:`ZoneCircle`) beside the polygon that contains it.

A zone with no period holds at every time. A period is on one of two clocks: UNIX seconds (an
instant a published zone gives, RFC 3339 in the API) or, with ``after_departure``, seconds after
the flight's departure (the clock of a plan's waypoint times; a local map's way of saying
"from t = 30 s"). A zone holds for a flight when one of its periods overlaps the time the
flight may be in the air, ``[departure, departure + horizon]``, and the flight does not hold the
zone's ``authorization`` (a zone that needs one, as an ED-269 ``REQ_AUTHORISATION`` zone does).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ActivePeriod", "ZoneCircle", "ZoneTerms"]


@dataclass(frozen=True)
class ActivePeriod:
    """A zone holds from ``start_s`` to ``end_s``: UNIX seconds, or after the departure.

    >>> ActivePeriod(1000.0, 1060.0).on_flight_clock(990.0)
    (10.0, 70.0)
    >>> ActivePeriod(30.0, 90.0, after_departure=True).on_flight_clock(990.0)
    (30.0, 90.0)
    """

    start_s: float
    end_s: float
    after_departure: bool = False

    def on_flight_clock(self, departure_unix_s: float) -> tuple[float, float]:
        """``(start, end)`` in seconds after a departure at ``departure_unix_s``."""
        if self.after_departure:
            return (self.start_s, self.end_s)
        return (self.start_s - departure_unix_s, self.end_s - departure_unix_s)


@dataclass(frozen=True)
class ZoneTerms:
    """One flight's terms: its departure (UNIX seconds) and the authorisations it holds.

    With the planner's horizon (``TimeAwareConfig.horizon_s``) they decide which zones hold
    (:func:`planner.problem.zones.holding`).
    """

    departure_unix_s: float = 0.0
    authorizations: frozenset[str] = frozenset()

    def window_s(self, period: ActivePeriod) -> tuple[float, float]:
        """The period on this flight's clock (seconds after its departure)."""
        return period.on_flight_clock(self.departure_unix_s)


@dataclass(frozen=True)
class ZoneCircle:
    """A zone published as a circle: its centre (m, the map's frame) and its radius (m).

    The zone's geometry is a polygon that contains the circle; the circle is what an authority
    published (a ground station's circular geofence).
    """

    x_m: float
    y_m: float
    radius_m: float
