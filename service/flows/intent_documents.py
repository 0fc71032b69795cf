"""An airspace intent as the store keeps it: written as strict JSON, read back strictly.

The document is JSON: the owner (the tenant, an API key's name), local metres, seconds after
departure, departure and expiry in UNIX seconds; a document without an owner (written before
tenants) belongs to ``anonymous``. Writing refuses any non-finite number; reading accepts
only a document whose every field has its type, whose numbers are finite and whose times
never go back. Anything else
(an older version's entry with ``NaN`` in it, a newer version's, one written by hand) is
:class:`UnreadableIntentError`, which the caller skips: one bad entry never reaches the planner.

>>> path = ((0.0, 0.0), (90.0, 0.0))
>>> intent = StoredIntent("a1", "ops", 100.0, 160.0, 0.5, 0.6, (0.0, 30.0), path)
>>> decode(encode(intent)) == intent
True
>>> decode(b'{"intent_id": "a1", "points_m": [[NaN, 0]]}')
Traceback (most recent call last):
...
service.flows.intent_documents.UnreadableIntentError: not JSON without NaN or infinities
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner import Motion, TimedPath
from service.app.api_keys import ANONYMOUS
from service.store import IntentExtent, IntentRecord

__all__ = ["StoredIntent", "UnreadableIntentError", "decode", "encode", "record_of"]

_EXTENT_SLACK_M = 0.5  # the extent's box is wider than the reach by this, against rounding
_EXTENT_SLACK_S = 1.0  # and starts this much before the departure


class UnreadableIntentError(ValueError):
    """A stored intent document this version cannot read (the reason is the message)."""


@dataclass(frozen=True)
class StoredIntent:
    """One accepted intent: ``times_s`` after departure at ``points_m`` (local metres).

    ``owner`` is the tenant that made it; ``departure_at`` and ``expires_at`` are UNIX seconds,
    and it occupies the airspace between them, holding at its last waypoint after arrival.
    """

    intent_id: str
    owner: str
    departure_at: float
    expires_at: float
    radius_m: float
    safety_distance_m: float
    times_s: tuple[float, ...]
    points_m: tuple[tuple[float, float], ...]

    @property
    def arrival_at(self) -> float:
        """Arrival at the last waypoint, UNIX seconds."""
        return self.departure_at + self.times_s[-1]

    def motion(self, epoch_s: float, label: str | None = None) -> Motion:
        """The intent on a clock whose zero is ``epoch_s`` (UNIX), holding until it expires.

        ``label`` is the motion's id (default: the intent's id).
        """
        flown = TimedPath(np.asarray(self.points_m, dtype=float), np.asarray(self.times_s))
        held = flown.shifted(self.departure_at - epoch_s).held_until(self.expires_at - epoch_s)
        ident = self.intent_id if label is None else label
        return Motion(ident, self.radius_m, self.safety_distance_m, held)


def encode(intent: StoredIntent) -> bytes:
    """The document to store (``ValueError`` if a number is not finite: never stored)."""
    document = {
        "intent_id": intent.intent_id,
        "owner": intent.owner,
        "departure_at": intent.departure_at,
        "expires_at": intent.expires_at,
        "radius_m": intent.radius_m,
        "safety_distance_m": intent.safety_distance_m,
        "times_s": list(intent.times_s),
        "points_m": [list(point) for point in intent.points_m],
    }
    return json.dumps(document, allow_nan=False, separators=(",", ":")).encode()


def record_of(intent: StoredIntent) -> IntentRecord:
    """The store's record of an intent: its document, owner and extent.

    The extent's box holds the path widened by the radius and safety distance (and a slack):
    two intents whose boxes or active windows do not overlap are farther apart than any
    separation :func:`planner.conflict_between` asks of them (both radii and the larger
    safety distance), so the store gives an accept only the intents whose extent overlaps.

    >>> intent = StoredIntent("a1", "ops", 100.0, 160.0, 0.5, 0.6, (0.0, 30.0), ((0, 0), (9, 4)))
    >>> record_of(intent).extent
    IntentExtent(min_x=-1.6, min_y=-1.6, max_x=10.6, max_y=5.6, starts_at_s=99.0)
    """
    points = np.asarray(intent.points_m, dtype=float)
    reach = intent.radius_m + intent.safety_distance_m + _EXTENT_SLACK_M
    low, high = points.min(axis=0) - reach, points.max(axis=0) + reach
    extent = IntentExtent(
        float(low[0]),
        float(low[1]),
        float(high[0]),
        float(high[1]),
        intent.departure_at - _EXTENT_SLACK_S,
    )
    return IntentRecord(intent.intent_id, intent.expires_at, encode(intent), extent, intent.owner)


def _refuse_constant(name: str) -> Any:
    raise UnreadableIntentError("not JSON without NaN or infinities")


def _number(document: dict[str, Any], key: str) -> float:
    value = document.get(key)
    if isinstance(value, int | float) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any float
            number = math.inf
        if math.isfinite(number):
            return number
    raise UnreadableIntentError(f"{key!r} is not a finite number")


def _numbers(values: object, what: str) -> tuple[float, ...]:
    if not isinstance(values, list) or not values:
        raise UnreadableIntentError(f"{what} is not a list of numbers")
    return tuple(_number({what: value}, what) for value in values)


def _points(values: object) -> tuple[tuple[float, float], ...]:
    if not isinstance(values, list) or not values:
        raise UnreadableIntentError("'points_m' is not a list of [x, y]")
    points = []
    for value in values:
        xy = _numbers(value, "'points_m'")
        if len(xy) != 2:
            raise UnreadableIntentError("'points_m' is not a list of [x, y]")
        points.append((xy[0], xy[1]))
    return tuple(points)


def decode(data: bytes) -> StoredIntent:
    """The intent a stored document holds, or :class:`UnreadableIntentError` saying why not."""
    try:
        document = json.loads(data, parse_constant=_refuse_constant)
    except UnreadableIntentError:
        raise
    except (ValueError, RecursionError) as error:  # bad bytes or JSON, too deep, too many digits
        raise UnreadableIntentError("not JSON") from error
    if not isinstance(document, dict):
        raise UnreadableIntentError("not a JSON object")
    intent_id = document.get("intent_id")
    if not isinstance(intent_id, str) or not intent_id:
        raise UnreadableIntentError("'intent_id' is not a string")
    owner = document.get("owner", ANONYMOUS)
    if not isinstance(owner, str) or not owner:
        raise UnreadableIntentError("'owner' is not a string")
    times = _numbers(document.get("times_s"), "'times_s'")
    points = _points(document.get("points_m"))
    if len(times) != len(points):
        raise UnreadableIntentError("'times_s' and 'points_m' differ in length")
    steps = zip(times, times[1:], strict=False)
    if times[0] < 0 or any(later < earlier for earlier, later in steps):
        raise UnreadableIntentError("'times_s' go back in time")
    intent = StoredIntent(
        intent_id,
        owner,
        _number(document, "departure_at"),
        _number(document, "expires_at"),
        _number(document, "radius_m"),
        _number(document, "safety_distance_m"),
        times,
        points,
    )
    if intent.radius_m <= 0 or intent.safety_distance_m < 0:
        raise UnreadableIntentError("the radius is not positive or the safety distance negative")
    if intent.expires_at < intent.arrival_at:
        raise UnreadableIntentError("it expires before it arrives")
    return intent
