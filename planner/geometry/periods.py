"""A zone's active periods read from JSON: ``[{"start": ..., "end": ...}, ...]``.

The one rule: a period's ``start`` and ``end`` are both RFC 3339 instants with a UTC offset
(``"2026-06-01T10:00:00Z"``: on the UNIX clock, compared with the flight's departure), or both
numbers, seconds after the flight's departure (the clock of the plan's waypoint times, ``t``).
``start < end``. Anything else is refused, naming the zone and the period.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from datetime import datetime
from typing import Any

from planner.core.errors import InvalidMapError
from planner.core.zones import ActivePeriod

__all__ = ["read_instant", "read_periods"]


def read_instant(text: str) -> float | None:
    """UNIX seconds of an RFC 3339 instant with an offset, None if it is not one.

    >>> read_instant("1970-01-01T00:01:00Z"), read_instant("1970-01-01T01:00:00+01:00")
    (60.0, 0.0)
    >>> read_instant("2026-06-01T10:00:00") is None, read_instant("soon") is None
    (True, True)
    """
    if "T" not in text.upper():
        return None
    try:
        instant = datetime.fromisoformat(text)
    except ValueError:
        return None
    return instant.timestamp() if instant.tzinfo is not None else None


def _period(item: Any, zone_id: str, index: int) -> ActivePeriod:
    where = f"zone {zone_id!r}: its active period {index}"
    if not isinstance(item, Mapping) or set(item) != {"start", "end"}:
        raise InvalidMapError(f"{where} must be {{'start': ..., 'end': ...}}", obstacle_id=zone_id)
    start, end = item["start"], item["end"]
    numbers = [isinstance(v, int | float) and not isinstance(v, bool) for v in (start, end)]
    if all(numbers):
        period = ActivePeriod(float(start), float(end), after_departure=True)
    elif isinstance(start, str) and isinstance(end, str):
        instants = read_instant(start), read_instant(end)
        if None in instants:
            raise InvalidMapError(
                f"{where}: start and end must be RFC 3339 instants with an offset "
                "(2026-06-01T10:00:00Z)",
                obstacle_id=zone_id,
            )
        period = ActivePeriod(*instants)  # type: ignore[arg-type]
    else:
        raise InvalidMapError(
            f"{where}: start and end must be both RFC 3339 instants or both numbers (seconds "
            "after departure)",
            obstacle_id=zone_id,
        )
    if not (math.isfinite(period.start_s) and math.isfinite(period.end_s)):
        raise InvalidMapError(f"{where} must be finite", obstacle_id=zone_id)
    if period.start_s >= period.end_s:
        raise InvalidMapError(f"{where} must start before it ends", obstacle_id=zone_id)
    return period


def read_periods(value: Any, zone_id: str) -> tuple[ActivePeriod, ...]:
    """The periods of ``value`` (a list of ``{start, end}``; None: no period, always active).

    >>> read_periods([{"start": 30, "end": 90}], "z")
    (ActivePeriod(start_s=30.0, end_s=90.0, after_departure=True),)
    >>> read_periods([{"start": 90, "end": 30}], "z")
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: zone 'z': its active period 0 must start before it ends
    """
    if value is None:
        return ()
    if not isinstance(value, list) or not value:
        raise InvalidMapError(
            f"zone {zone_id!r}: active must be a non-empty list of periods", obstacle_id=zone_id
        )
    return tuple(_period(item, zone_id, index) for index, item in enumerate(value))
