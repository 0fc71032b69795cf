"""The store check behind /readyz: a ping per interval at most, the store's reason if it fails."""

from __future__ import annotations

import threading

import anyio

from service.app.store_check import StoreCheck
from service.store import StoreUnavailableError


class _Store:
    """A store whose ping fails while ``down`` holds a reason; it counts its pings."""

    def __init__(self) -> None:
        self.down: str | None = None
        self.pings = 0
        self.entered = threading.Event()
        self.release = threading.Event()
        self.release.set()

    def ping(self) -> None:
        self.pings += 1
        self.entered.set()
        assert self.release.wait(10)
        if self.down is not None:
            raise StoreUnavailableError(self.down)


class _Clock:
    def __init__(self) -> None:
        self.now_s = 100.0

    def __call__(self) -> float:
        return self.now_s


def test_the_answer_is_kept_for_the_interval_then_the_store_is_asked_again():
    store, clock = _Store(), _Clock()
    check = StoreCheck(store, interval_s=1.0, clock=clock)  # type: ignore[arg-type]
    assert check.problem_now() is None and store.pings == 1
    store.down = "redis does not answer"
    clock.now_s += 0.99
    assert check.problem_now() is None and store.pings == 1  # still the fresh answer
    clock.now_s += 0.01
    assert check.problem_now() == "redis does not answer" and store.pings == 2
    store.down = None
    assert check.problem_now() == "redis does not answer"  # kept: it is fresh
    clock.now_s += 1.0
    assert anyio.run(check.problem) is None and store.pings == 3  # the async way: a thread


def test_a_slow_ping_is_the_one_every_waiting_caller_takes():
    store, clock = _Store(), _Clock()
    check = StoreCheck(store, interval_s=1.0, clock=clock)  # type: ignore[arg-type]
    store.down, store.release = "slow", threading.Event()
    answers: list[str | None] = []
    first = threading.Thread(target=lambda: answers.append(check.problem_now()))
    first.start()
    assert store.entered.wait(10)
    second = threading.Thread(target=lambda: answers.append(check.problem_now()))
    second.start()
    store.release.set()
    first.join(10)
    second.join(10)
    assert answers == ["slow", "slow"] and store.pings == 1
