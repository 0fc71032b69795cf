"""Issue 20's store under races: two processes on one store (a SQLite file, or one redis-server).

Each test forks two processes that open their own connection and meet at barriers, so their
calls overlap. On Redis the conflict check also waits inside the transaction until the other
process has read too (both read the same state; one EXEC must fail): the race is forced, not
hoped for, and the tests count the retries it causes. SQLite's write lock lets one process in
at a time, so there the second waits at ``BEGIN IMMEDIATE`` instead.
"""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Callable, Sequence
from typing import Any

from service.store import IntentExtent, IntentRecord, StateStore

TIMEOUT_S = 60.0
_FORK = multiprocessing.get_context("fork")


def _in_two_processes(spec, work: Callable[[StateStore, int, Any], Any]) -> list[Any]:
    """What ``work(store, index, barrier)`` returned in each of two forked processes, by index."""
    barrier, results = _FORK.Barrier(2, timeout=TIMEOUT_S), _FORK.Queue()

    def run(index: int) -> None:
        store = spec.open()
        try:
            barrier.wait()
            results.put((index, work(store, index, barrier)))
        except BaseException as error:  # reported to the parent, which fails the test
            results.put((index, error))
        finally:
            store.close()

    processes = [_FORK.Process(target=run, args=(index,)) for index in range(2)]
    for process in processes:
        process.start()
    found = dict(results.get(timeout=TIMEOUT_S) for _ in processes)
    for process in processes:
        process.join(TIMEOUT_S)
    for value in found.values():
        if isinstance(value, BaseException):
            raise value
    return [found[0], found[1]]


def _slot_intent(name: str, slot: int, ovn: str = "v1") -> IntentRecord:
    """An intent over slot ``slot``'s box; intents of one slot conflict, of two never."""
    document = json.dumps({"id": name, "slot": slot}).encode()
    box = IntentExtent(100.0 * slot, 0.0, 100.0 * slot + 50.0, 50.0, 0.0)
    return IntentRecord(name, 1e12, document, box, None, ovn)


def _slot(record: IntentRecord) -> int:
    return int(json.loads(record.document)["slot"])


_LOCKED_OUT_S = 1.0  # SQLite: how long the first in waits to see the other kept out


def test_two_processes_updating_one_intent_with_one_ovn_exactly_one_wins(store_spec):
    """Redis: both read ovn v0 before either writes. SQLite: the second is kept out meanwhile.

    In each process the check (run after the ovn compare, before the write) waits for the
    other to be calling too; on Redis then until the other is in its check as well (it must
    come: nothing holds it back), on SQLite for a second in which the other must not come (the
    write lock holds it at ``BEGIN IMMEDIATE``).
    """
    seed = store_spec.open()
    seed.accept_intent("m", _slot_intent("a", 0, "v0"), lambda near: None, 0.0)
    seed.close()
    calling, entered = [_FORK.Event() for _ in range(2)], [_FORK.Event() for _ in range(2)]
    on_redis = store_spec.kind == "redis"

    def update(store: StateStore, index: int, barrier: Any) -> Any:
        other_came: list[bool] = []

        def check(near: Sequence[IntentRecord]) -> IntentRecord | None:
            entered[index].set()
            assert calling[1 - index].wait(TIMEOUT_S)
            other_came.append(entered[1 - index].wait(TIMEOUT_S if on_redis else _LOCKED_OUT_S))
            return None

        mine = _slot_intent("a", 0, f"v{index + 1}")
        calling[index].set()
        return store.update_intent("m", "a", "v0", mine, check, 1.0), other_came

    (first, first_saw), (second, second_saw) = _in_two_processes(store_spec, update)
    assert sorted([first.outcome, second.outcome]) == ["stale", "updated"]
    winner, loser = (first, second) if first.outcome == "updated" else (second, first)
    assert loser.current == winner.current  # the loser is told the version that won
    check = store_spec.open()
    assert check.active_intents("m", 1.0) == [winner.current]
    assert [c.kind for c in check.intent_changes("m", 0, 10)] == ["created", "changed"]
    if on_redis:  # both passed the ovn compare; the loser's EXEC failed, and it read v1 or v2
        assert first_saw == second_saw == [True]
    else:  # only the winner reached its check, and the loser never came while it was there
        assert sorted([first_saw, second_saw]) == [[], [False]]
    check.close()


def test_fifty_conflicting_accepts_from_two_processes_lose_nothing_and_never_both_win(store_spec):
    forced = store_spec.kind == "redis"

    def accept_all(store: StateStore, index: int, barrier: Any) -> Any:
        accepted, refused, checks = [], [], 0
        for slot in range(50):
            first_check = True

            def check(near: Sequence[IntentRecord], slot: int = slot) -> IntentRecord | None:
                nonlocal first_check, checks
                checks += 1
                if forced and first_check:  # both read the slot empty before either writes
                    first_check = False
                    barrier.wait()
                return next((r for r in near if _slot(r) == slot), None)

            barrier.wait()
            candidate = _slot_intent(f"p{index}-{slot:02d}", slot)
            found = store.accept_intent("m", candidate, check, 0.0)
            (accepted if found is None else refused).append((candidate.intent_id, found))
        return accepted, refused, checks

    results = _in_two_processes(store_spec, accept_all)
    store = store_spec.open()
    stored = store.active_intents("m", 0.0)
    slots = sorted(_slot(record) for record in stored)
    assert slots == list(range(50))  # one per slot: no two conflicting intents both accepted
    won = sorted(name for accepted, _, _ in results for name, _ in accepted)
    assert won == [record.intent_id for record in stored]  # nothing accepted is lost
    for _, refused, _ in results:
        for name, found in refused:
            assert found in stored and _slot(found) == int(name[-2:])
    assert [c.intent_id for c in store.intent_changes("m", 0, 100)] == _logged_creations(store)
    assert store.latest_change("m") == 50
    if forced:  # every slot raced: the loser's EXEC failed and it checked again
        assert sum(checks for _, _, checks in results) == 150
    store.close()


def _logged_creations(store: StateStore) -> list[str]:
    """The created intents as the log numbers them (checked gap-free from 1)."""
    changes = store.intent_changes("m", 0, 100)
    assert [change.seq for change in changes] == list(range(1, len(changes) + 1))
    assert {change.kind for change in changes} == {"created"}
    return [change.intent_id for change in changes]


def test_the_change_log_stays_gap_free_under_two_concurrent_writers(store_spec):
    def churn(store: StateStore, index: int, barrier: Any) -> Any:
        for step in range(15):
            barrier.wait()
            name, slot = f"p{index}-{step:02d}", 2 * step + index
            assert (
                store.accept_intent("m", _slot_intent(name, slot), lambda near: None, 0.0) is None
            )
            moved = _slot_intent(name, slot, "v2")
            assert store.update_intent("m", name, "v1", moved, lambda n: None, 1.0).outcome == (
                "updated"
            )
            assert store.release_intent("m", name, "v2", now_s=2.0).outcome == "updated"
        return None

    _in_two_processes(store_spec, churn)
    store = store_spec.open()
    changes = store.intent_changes("m", 0, 1000)
    assert [change.seq for change in changes] == list(range(1, 91))
    assert store.latest_change("m") == 90
    by_intent: dict[str, list[tuple[str, str | None]]] = {}
    for change in changes:
        by_intent.setdefault(change.intent_id, []).append((change.kind, change.record.ovn))
    expected = [("created", "v1"), ("changed", "v2"), ("deleted", "v2")]
    assert len(by_intent) == 30 and all(seen == expected for seen in by_intent.values())
    store.close()


def test_two_racing_batches_that_meet_at_one_slot_are_accepted_whole_or_not_at_all(store_spec):
    def batch(store: StateStore, index: int, barrier: Any) -> Any:
        refusals = []
        for round_ in range(10):
            barrier.wait()
            slots = range(4 * index, 4 * index + 5)  # slots 0-4 and 4-8: they share slot 4
            candidates = [_slot_intent(f"p{index}-{slot}", slot) for slot in slots]

            def check(candidate: IntentRecord, near: Sequence[IntentRecord]) -> Any:
                return next((r for r in near if _slot(r) == _slot(candidate)), None)

            refusals.append(store.accept_intents(f"m{round_}", candidates, check, 0.0))
        return refusals

    first, second = _in_two_processes(store_spec, batch)
    store = store_spec.open()
    for round_ in range(10):
        names = sorted(record.intent_id for record in store.active_intents(f"m{round_}", 0.0))
        won = 0 if first[round_] is None else 1
        assert names == sorted(f"p{won}-{slot}" for slot in range(4 * won, 4 * won + 5))
        refused = (second if won == 0 else first)[round_]
        assert refused is not None and refused[0] == (0 if won == 0 else 4)
        assert store.latest_change(f"m{round_}") == 5
    store.close()
