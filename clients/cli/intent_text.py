"""Intents for the terminal: a short table of a listing, a block per intent, or their JSON.

Times are UTC to the second (``2027-01-15T08:30:00Z``); ``-`` where the intent has no figure
(an intent sent as extents has no arrival).

>>> from clients.intent_results import Intent
>>> from clients.utm import State
>>> intent = Intent("3f2a", "demo", "ovn-1", 2, 1800001800.0, None, 1800002400.0, None, None,
...     (), State.ACTIVATED, 1, (), reserved_area_time_m2s=1.5e6)
>>> print(listing([intent], others=3))
intent_id  state      prio  ver  departs               expires               vols  conflicts
3f2a       Activated     1    2  2027-01-15T08:30:00Z  2027-01-15T08:40:00Z     0          0
3 other tenants' intents take airspace here
>>> print(block(intent).splitlines()[4])
ovn:        ovn-1
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from datetime import UTC, datetime
from enum import Enum
from typing import Any

from clients.intent_results import Intent

__all__ = ["block", "listing", "to_json_text"]

_COLUMNS = ("intent_id", "state", "prio", "ver", "departs", "expires", "vols", "conflicts")


def _utc(unix_s: float | None) -> str:
    if unix_s is None:
        return "-"
    return datetime.fromtimestamp(unix_s, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _row(intent: Intent) -> list[str]:
    return [
        intent.intent_id,
        intent.state.value,
        str(intent.priority),
        str(intent.version),
        _utc(intent.departure_at),
        _utc(intent.expires_at),
        str(len(intent.volumes or ())),
        str(len(intent.conflicts)),
    ]


def listing(intents: Sequence[Intent], others: int = 0) -> str:
    """One row per intent under a header (numbers right-aligned), and the others' count."""
    rows = [list(_COLUMNS), *(_row(intent) for intent in intents)]
    widths = [max(len(row[i]) for row in rows) for i in range(len(_COLUMNS))]
    text = {0, 1, 4, 5}  # left-aligned; the counts are right-aligned
    lines = [
        "  ".join(
            cell.ljust(widths[i]) if i in text else cell.rjust(widths[i])
            for i, cell in enumerate(row)
        ).rstrip()
        for row in rows
    ]
    if others:
        lines.append(f"{others} other tenants' intents take airspace here")
    return "\n".join(lines)


def block(intent: Intent) -> str:
    """The intent as a few ``name: value`` lines (what a change or a deletion needs first)."""
    conflicts = ", ".join(
        f"{c.intent_id or 'another tenant'} (priority {c.priority}) from {_utc(c.starts_at)}"
        for c in intent.conflicts
    )
    lines = {
        "intent_id": intent.intent_id,
        "map_id": intent.map_id,
        "state": intent.state.value,
        "priority": str(intent.priority),
        "ovn": intent.ovn,
        "version": str(intent.version),
        "departs": _utc(intent.departure_at),
        "arrives": _utc(intent.arrival_at),
        "expires": _utc(intent.expires_at),
        "volumes": str(len(intent.volumes or ())),
        "area_time": f"{intent.reserved_area_time_m2s:.4g} m2 s",
        "conflicts": conflicts or "none",
    }
    return "\n".join(f"{name + ':':<11} {value}" for name, value in lines.items())


def _plain(value: Any) -> Any:
    if isinstance(value, datetime):
        return value.astimezone(UTC).isoformat().replace("+00:00", "Z")
    if isinstance(value, Enum):
        return value.value
    raise TypeError(f"not JSON: {type(value).__name__}")


def to_json_text(value: Any) -> str:
    """A client dataclass (or a list of them) as indented JSON: times RFC 3339, states text."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    elif isinstance(value, list | tuple):
        value = [dataclasses.asdict(item) for item in value]
    return json.dumps(value, indent=2, default=_plain)
