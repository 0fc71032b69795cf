"""The load of the UTM intents bench: intent bodies sent open-loop, back to back or at once.

The bodies are flights of :mod:`bench.suites.utm_flights`.
:func:`send_load` sends checks at a fixed offered rate from a pool of sender threads,
each with a kept-alive lean connection (:mod:`bench.common.lean_http`: the generator shares the
servers' cores) to every replica (check ``i`` goes to replica ``i % n``), and
times each from the moment it was due (so a server that falls behind pays for the queue: no
coordinated omission); with no rate, the senders send back to back (closed loop). Each check
also records how late its own sender wrote it (:attr:`Check.sender_late_s`): a generator that
cannot keep its schedule on a loaded machine shows it there, apart from the server's queue.
:func:`post_at_once` releases many posts together on fresh connections.
"""

from __future__ import annotations

import gc
import http.client
import queue
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import orjson

from bench.common.lean_http import LeanConnection
from bench.common.service_process import Server

__all__ = [
    "Check",
    "LoadPlan",
    "intents_path",
    "post_at_once",
    "send_load",
]

TIMEOUT_S = 900.0  # a refusal may plan a suggestion; a server far behind answers late


def intents_path(map_id: str) -> str:
    """The intents route of a map."""
    return f"/v1/airspace/{map_id}/intents"


@dataclass(frozen=True)
class LoadPlan:
    """What to send: the bodies in order, their kinds, the offered rate (None: back to back)."""

    bodies: tuple[bytes, ...]
    kinds: tuple[str, ...]
    rate_per_s: float | None
    senders: int


@dataclass(frozen=True)
class Check:
    """One intent check: its kind, replica, status, the id it was given, its latency.

    ``suggested``: a 409 that carried a suggestion (a refusal may come without one, busy).
    ``lane``: a 409 whose suggestion was planned (in its process's suggestion lane), carried or
    not: such a check's answer waited for a plan, up to the suggestion deadline;
    ``lane_outcome`` what that plan gave. ``handed_out``: a 409 answered while its suggestion
    still planned (another check had arrived), the ``suggestion_url`` to read it from later.
    ``sender_late_s``: how long after the later of its due time and the moment a free sender
    took it its request was written (the load generator's own lateness: a sender that woke
    late, or waited for a core or the GIL); the time it waited for a free sender is the
    client's queue, counted in ``latency_s`` and not here.
    """

    index: int
    kind: str
    replica: int
    status: int
    intent_id: str | None
    latency_s: float
    done_s: float  # perf_counter when its answer was read
    suggested: bool = False
    sender_late_s: float = 0.0
    lane: bool = False
    lane_outcome: str = ""  # a lane check's: "suggested", or the failure's problem code
    handed_out: str | None = None


def _connection(server: Server) -> http.client.HTTPConnection:
    return http.client.HTTPConnection(server.host, server.port, TIMEOUT_S)


def _post(
    conn: http.client.HTTPConnection, path: str, body: bytes
) -> tuple[int, dict[str, Any] | None]:
    conn.request("POST", path, body=body, headers={"Content-Type": "application/json"})
    answer = conn.getresponse()
    content = answer.read()
    data = orjson.loads(content) if content else None
    return answer.status, data if isinstance(data, dict) else None


def _lane_outcome(status: int, problem: dict[str, Any]) -> str:
    """What a 409's suggestion planned in the lane gave: "suggested", the failure's code, or "".

    A suggestion planned and failed says ``no suggestion (<code>): ...``; the refusals the lane
    turned away, or that had nothing to plan, say why otherwise ("": not planned), those whose
    start or goal no plan can use as ``no suggestion from these ends (<code>): ...``.
    """
    if status != 409:
        return ""
    if problem.get("suggestion") is not None:
        return "suggested"
    reason = str(problem.get("suggestion_reason") or "")
    if not reason.startswith(_PLANNED_IN_VAIN):
        return ""
    return reason.removeprefix(_PLANNED_IN_VAIN).split(")", 1)[0]


_PLANNED_IN_VAIN = "no suggestion ("


class _Sender:
    """One sender thread's lean connections (one per replica), reopened after a failure."""

    def __init__(self, replicas: Sequence[Server], path: str) -> None:
        self._path = path
        self._conns = [LeanConnection(server.host, server.port, TIMEOUT_S) for server in replicas]

    def post(self, replica: int, body: bytes) -> tuple[int, dict[str, Any] | None]:
        """The answer's status and JSON (status 0: no answer, after one more try).

        A kept-alive connection the server closed is opened again and the post sent once more.
        """
        for _ in range(2):
            try:
                status, content = self._conns[replica].post(self._path, body)
            except (OSError, ValueError):  # ValueError: a status line it cannot read
                self._conns[replica].close()
                continue
            data = orjson.loads(content) if content else None
            return status, data if isinstance(data, dict) else None
        return 0, None

    def close(self) -> None:
        for conn in self._conns:
            conn.close()


@contextmanager
def _collector_paused() -> Iterator[None]:
    """No cyclic garbage collection in this process meanwhile (the senders' timing).

    The generator keeps every flight it drew and every answer it read; a full collection over
    them stopped all its senders at once, for as long as it ran, and each check due then was
    written late and timed from its due time, as if the servers had been slow. The answers are
    freed by reference counting; what cycles they leave is collected after the run.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def send_load(replicas: Sequence[Server], map_id: str, plan: LoadPlan) -> tuple[list[Check], float]:
    """Send the plan's checks; every check, and the seconds from the first due to the last done."""
    due: queue.Queue[tuple[int, float] | None] = queue.Queue()
    checks: list[Check] = []
    lock = threading.Lock()
    path = intents_path(map_id)

    def work() -> None:
        sender = _Sender(replicas, path)
        try:
            while (item := due.get()) is not None:
                index, due_s = item
                taken_s = time.perf_counter()
                if plan.rate_per_s is None:
                    due_s = taken_s
                else:
                    time.sleep(max(0.0, due_s - taken_s))
                late_s = time.perf_counter() - max(due_s, taken_s)
                status, data = sender.post(index % len(replicas), plan.bodies[index])
                done = time.perf_counter()
                intent_id = (data or {}).get("intent_id") if status == 201 else None
                outcome = _lane_outcome(status, data or {})
                handed = (data or {}).get("suggestion_url") if status == 409 else None
                check = Check(
                    index,
                    plan.kinds[index],
                    index % len(replicas),
                    status,
                    intent_id,
                    done - due_s,
                    done,
                    outcome == "suggested",
                    late_s,
                    bool(outcome),
                    outcome,
                    handed,
                )
                with lock:
                    checks.append(check)
        finally:
            sender.close()

    threads = [threading.Thread(target=work, daemon=True) for _ in range(plan.senders)]
    with _collector_paused():
        for thread in threads:
            thread.start()
        started = time.perf_counter() + 0.05
        for index in range(len(plan.bodies)):
            offset = 0.0 if plan.rate_per_s is None else index / plan.rate_per_s
            due.put((index, started + offset))
        for _ in threads:
            due.put(None)
        for thread in threads:
            thread.join()
    wall = max(check.done_s for check in checks) - started if checks else float("nan")
    return sorted(checks, key=lambda check: check.index), wall


def handed_out_states(
    replicas: Sequence[Server], checks: Sequence[Check]
) -> list[tuple[str, float | None]]:
    """What each suggestion handed out later became, read once it no longer plans.

    Its state (``planned``, ``failed``, or the status of an answer without one) and, planned,
    its ``planning_ms``; read for at most :data:`TIMEOUT_S` in all.
    """
    kept = []
    deadline = time.monotonic() + TIMEOUT_S
    for check in checks:
        if check.handed_out is None:
            continue
        conn = _connection(replicas[check.replica])
        try:
            kept.append(_kept_state(conn, check.handed_out, deadline))
        finally:
            conn.close()
    return kept


def _kept_state(
    conn: http.client.HTTPConnection, url: str, deadline: float
) -> tuple[str, float | None]:
    while True:
        conn.request("GET", url)
        answer = conn.getresponse()
        content = answer.read()
        if answer.status != 202 or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    if answer.status != 200:
        return str(answer.status), None
    kept = orjson.loads(content)
    planned = kept["suggestion"]
    return str(kept["state"]), None if planned is None else float(planned["planning_ms"])


def post_at_once(
    targets: Sequence[tuple[Server, str, bytes]],
) -> list[tuple[int, dict[str, Any] | None]]:
    """POST every body at once (one thread and fresh connection each, released together)."""
    barrier = threading.Barrier(len(targets))

    def send(target: tuple[Server, str, bytes]) -> tuple[int, dict[str, Any] | None]:
        server, path, body = target
        conn = _connection(server)
        try:
            conn.connect()
            barrier.wait()
            return _post(conn, path, body)
        except (OSError, http.client.HTTPException):
            return 0, None  # no answer (counted apart from 201 and 409)
        finally:
            conn.close()

    with ThreadPoolExecutor(len(targets)) as pool:
        return list(pool.map(send, targets))
