"""The least delay after which a flight's volumes clear the airspace (flown as planned, later).

A clearing's cheap, sure way out (:mod:`service.flows.clearing`): where planning around the
volumes is slow or finds no way, a plan already made departs later by the least delay that
clears every intent that could refuse it.
"""

from __future__ import annotations

from collections.abc import Sequence

from service.flows.intent_documents import StoredIntent
from service.utm import Volume, first_conflict

__all__ = ["MAX_SLIDES", "earliest_clear_shift", "refusers_of"]

MAX_SLIDES = 512
"""Delays looked at, at most, for one flight."""
_AFTER_S = 1e-3  # a delay goes this much past the end of the window it clears


def refusers_of(intents: Sequence[StoredIntent], priority: int) -> tuple[StoredIntent, ...]:
    """The intents that refuse a new one of ``priority`` they meet (F3548: not lower)."""
    return tuple(intent for intent in intents if intent.priority >= priority)


def _shifted(volumes: Sequence[Volume], delay_s: float) -> list[Volume]:
    return [v.delayed(delay_s) for v in volumes]


def earliest_clear_shift(
    volumes: Sequence[Volume],
    refusers: Sequence[StoredIntent],
    max_delay_s: float,
    max_slides: int = MAX_SLIDES,
) -> float | None:
    """The least delay (>= 0 s) after which ``volumes`` meet none of the refusers' airspace.

    None when it is more than ``max_delay_s`` or not found in ``max_slides`` steps. Each step
    moves past the end of one window the delay falls in (a pair of volumes that meet in space
    and whose windows overlap at that delay): the least delay outside them all.
    """
    delay = 0.0
    for _ in range(max_slides):
        moved = _shifted(volumes, delay)
        met = next(
            (
                (other, hit)
                for other in refusers
                if (hit := first_conflict(moved, other.airspace)) is not None
            ),
            None,
        )
        if met is None:
            return delay
        other, hit = met
        delay = other.airspace[hit.theirs].end_s - volumes[hit.mine].start_s + _AFTER_S
        if delay > max_delay_s:
            return None
    return None
