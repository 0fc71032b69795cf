"""The app's clocks: UNIX time for the airspace, and the monotonic clock and sleep of pacing.

Every reading of the time that an answer depends on goes through the runtime's :class:`Clock`:
intents' departures, expiry and conflicts, a fleet's epoch, a ``deconflict`` plan's intents, a
plan's default departure (which zones hold) and maps' last use and idle expiry (``unix_s``), and
the pace of a realtime replanning stream (``monotonic_s`` and ``sleep``). The service runs on
the system's clocks; a test gives ``create_app`` one it moves by hand. Deadlines and metrics
keep to ``time.monotonic`` and ``time.perf_counter``: they bound work and measure it, and no
answer's content depends on them.
"""

from __future__ import annotations

import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass

import anyio

__all__ = ["Clock"]


@dataclass(frozen=True)
class Clock:
    """Where the app reads the time and how it waits (seconds throughout).

    >>> Clock().unix_s() > 1.6e9
    True
    """

    unix_s: Callable[[], float] = time.time
    monotonic_s: Callable[[], float] = time.monotonic
    sleep: Callable[[float], Awaitable[None]] = anyio.sleep
