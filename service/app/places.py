"""An admitted request's place in the planning queue, and the thread slots it waits for.

A :class:`Place` gives every deadline of one request (they share its cancel flag);
:func:`acquire` waits for a slot of a limiter (the planning threads, a share of them) no longer
than a deadline, and says that running out of it there is load (503 ``overloaded``), not the
request's own work.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import anyio

from planner import Deadline
from service.problems.errors import OverloadedError

__all__ = ["Place", "acquire", "share_of"]


@dataclass(frozen=True, eq=False)
class Place:
    """One admitted request's place in the queue: its admission, and the cancel flag it shares.

    Every deadline of the request (:meth:`deadline`) counts from the admission (once its body
    had arrived) and shares the one cancel flag, so a shutdown or a client that goes away stops
    all of its work.
    """

    admitted_at: float
    cancelled: threading.Event = field(default_factory=threading.Event)

    def deadline(self, budget_s: float) -> Deadline:
        """The deadline ``budget_s`` seconds after the admission, sharing the cancel flag."""
        return Deadline(self.admitted_at + budget_s, budget_s, self.cancelled)


async def acquire(limiter: anyio.CapacityLimiter, deadline: Deadline, stage: str) -> None:
    """A slot of ``limiter``, waited for until ``deadline``; past it :class:`OverloadedError`.

    A free slot is taken even past the deadline (the work then stops at its first check, with
    the stage that used the time up); a request that found every slot busy until its deadline
    was refused for load, not for its own work: 503 with ``Retry-After``.
    """
    try:  # a free slot at once: no timer, no trip through the event loop
        limiter.acquire_nowait()
        return
    except anyio.WouldBlock:
        pass
    with anyio.move_on_after(max(deadline.remaining_s(), 0.0)) as waiting:
        await limiter.acquire()
    if waiting.cancelled_caught:
        raise OverloadedError(
            f"no planning thread came free within the deadline of {deadline.budget_s or 0.0:g} s "
            f"({stage}: all {limiter.total_tokens:g} busy); retry shortly"
        )


def share_of(threads: int, share: float) -> anyio.CapacityLimiter:
    """A limiter of ``share`` of ``threads`` (rounded down, at least one)."""
    return anyio.CapacityLimiter(max(1, int(threads * share)))
