"""The Redis store's one optimistic transaction: WATCH, read and decide, MULTI/EXEC, retried.

An attempt reads the watched keys (a pipeline in immediate mode), then either returns without
writing or calls ``multi()`` and queues its writes, which :func:`optimistic` executes. When a
watched key changed meanwhile, EXEC fails and the attempt runs again on the new state, a
bounded number of times; past them the step is refused as contended (the caller may retry).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import redis
from redis.client import Pipeline

from service.store.base import StoreUnavailableError

__all__ = ["optimistic"]

T = TypeVar("T")


def optimistic(
    client: redis.Redis,
    attempt: Callable[[Pipeline], T],
    watched: tuple[str, ...],
    attempts: int,
    contended: str,
) -> T:
    """What ``attempt`` returns, its queued writes committed atomically with what it read.

    Raises :class:`StoreUnavailableError` (``contended``) after ``attempts`` failed EXECs;
    errors of ``attempt`` and of the server propagate (the pipeline is reset either way).
    """
    with client.pipeline() as pipe:
        for _ in range(attempts):
            try:
                pipe.watch(*watched)
                result = attempt(pipe)
                if pipe.explicit_transaction:
                    pipe.execute()
                return result
            except redis.WatchError:
                continue
    raise StoreUnavailableError(contended)
