"""One deadline and cancel flag for a whole planning call, checked by every stage.

A :class:`Deadline` is made once (when a request arrives, or when ``plan`` is called) and passed
down to every pass, search chunk, APF descent and shortcut; each stage calls
:meth:`Deadline.check` between bounded pieces of work. Cancelling it (a client that went away,
a shutdown) stops the work at the next check, from any thread.
"""

from __future__ import annotations

import math
import threading
import time

from planner.core.errors import PlanningCancelledError, PlanningTimeoutError

__all__ = ["Deadline"]


class Deadline:
    """A point in time (``time.monotonic``) past which planning stops, and a cancel flag.

    ``budget_s`` is the budget it was given, for messages; ``None`` means no time limit.
    Children (:meth:`within`) end no later than their parent and share its cancel flag.

    >>> deadline = Deadline.after(5.0)
    >>> 4.9 < deadline.remaining_s() <= 5.0, deadline.expired
    (True, False)
    >>> deadline.cancel()
    >>> deadline.check("search")
    Traceback (most recent call last):
    ...
    planner.core.errors.PlanningCancelledError: planning was cancelled (during search)
    >>> Deadline.after(0.0).check("map build")
    Traceback (most recent call last):
    ...
    planner.core.errors.PlanningTimeoutError: planning took longer than the deadline of 0 s ...
    """

    __slots__ = ("_cancelled", "budget_s", "expires_at")

    def __init__(
        self,
        expires_at: float = math.inf,
        budget_s: float | None = None,
        cancelled: threading.Event | None = None,
    ) -> None:
        self.expires_at = expires_at
        self.budget_s = budget_s
        self._cancelled = cancelled if cancelled is not None else threading.Event()

    @classmethod
    def after(cls, seconds: float | None, *, started_at: float | None = None) -> Deadline:
        """A deadline ``seconds`` after ``started_at`` (default now); ``None``: no time limit."""
        if seconds is None:
            return cls()
        start = time.monotonic() if started_at is None else started_at
        return cls(start + float(seconds), float(seconds))

    @classmethod
    def never(cls) -> Deadline:
        """No time limit (it can still be cancelled)."""
        return cls()

    def within(self, seconds: float | None) -> Deadline:
        """A child that ends ``seconds`` from now or with this one, whichever is sooner."""
        own = math.inf if seconds is None else time.monotonic() + float(seconds)
        expires_at = min(own, self.expires_at)
        budget = self.budget_s if expires_at == self.expires_at else seconds
        return Deadline(expires_at, budget, self._cancelled)

    def until(self, other: Deadline) -> Deadline:
        """A child ending with this deadline or with ``other``, whichever is sooner (its budget).

        The child shares this one's cancel flag only: cancelling ``other`` does not reach it.

        >>> step, session = Deadline(10.0, 4.0), Deadline(12.0, 600.0)
        >>> (step.until(session).expires_at, step.until(Deadline(11.0, 600.0)).budget_s)
        (10.0, 4.0)
        >>> step.until(Deadline(9.0, 600.0)).budget_s
        600.0
        """
        if other.expires_at < self.expires_at:
            return Deadline(other.expires_at, other.budget_s, self._cancelled)
        return Deadline(self.expires_at, self.budget_s, self._cancelled)

    def remaining_s(self) -> float:
        """Seconds left (``inf`` without a limit; negative once past)."""
        return self.expires_at - time.monotonic()

    @property
    def expired(self) -> bool:
        """Whether the time is up."""
        return time.monotonic() >= self.expires_at

    @property
    def cancelled(self) -> bool:
        """Whether someone cancelled the work."""
        return self._cancelled.is_set()

    def cancel(self) -> None:
        """Stop the work at its next check (thread-safe)."""
        self._cancelled.set()

    def check(self, stage: str) -> None:
        """Raise the typed error if the work must stop; ``stage`` says where it stopped."""
        if self._cancelled.is_set():
            raise PlanningCancelledError(stage)
        if time.monotonic() >= self.expires_at:
            raise PlanningTimeoutError(self.budget_s or 0.0, stage=stage)
