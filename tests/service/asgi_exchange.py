"""Requests to the ASGI app under the test's control: a body in parts, the client's stay.

An :class:`Exchange` is one request whose receive channel the test drives (a body that
trickles, a client that stays or goes); :func:`run_bounded` runs a scenario inside one event
loop with a bound on the whole of it, so that a request the service keeps waiting fails the
test instead of hanging it.
"""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable
from typing import Any

import anyio

PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
SCENARIO_BOUND_S = 60.0

Message = dict[str, Any]


def scope_of(method: str, path: str, length: int, client: str = "10.0.0.1") -> Message:
    headers = [(b"content-type", b"application/json"), (b"content-length", str(length).encode())]
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "method": method,
        "path": path,
        "raw_path": path.encode(),
        "query_string": b"",
        "headers": headers,
        "http_version": "1.1",
        "scheme": "http",
        "server": ("test", 80),
        "client": (client, 40000),
        "root_path": "",
    }


class Exchange:
    """One request to the app: its body in parts, the client's stay, and what came back."""

    def __init__(self, parts: list[bytes], declared: int | None = None) -> None:
        self.parts = list(parts)
        self.declared = sum(map(len, parts)) if declared is None else declared
        self.asked = 0  # receive() calls so far
        self.more = anyio.Event()  # the next part (or the disconnect) may go
        self.leave = anyio.Event()  # the client goes away once its body is sent
        self.status: int | None = None
        self.headers: dict[str, str] = {}
        self.body = b""

    async def receive(self) -> Message:
        self.asked += 1
        if self.parts:
            if self.asked > 1:
                await self.more.wait()
                self.more = anyio.Event()
            part = self.parts.pop(0)
            return {"type": "http.request", "body": part, "more_body": bool(self.parts)}
        await self.leave.wait()
        return {"type": "http.disconnect"}

    async def send(self, message: Message) -> None:
        if message["type"] == "http.response.start":
            self.status = message["status"]
            self.headers = {k.decode().lower(): v.decode() for k, v in message["headers"]}
        elif message["type"] == "http.response.body":
            self.body += message.get("body", b"")

    def problem_code(self) -> str:
        return str(json.loads(self.body)["code"])


async def until(condition: Callable[[], bool]) -> None:
    """Wait, polling the condition (the scenario's bound fails a test that waits forever)."""
    while not condition():
        await anyio.sleep(0.01)


async def call(app: Any, method: str, path: str, body: Any = None, client: str = "10.0.0.9"):
    """A whole request at once, the client staying until the answer is complete."""
    data = b"" if body is None else json.dumps(body).encode()
    exchange = Exchange([data])
    await app(scope_of(method, path, len(data), client), exchange.receive, exchange.send)
    return exchange


def run_bounded(scenario: Callable[[], Awaitable[None]]) -> None:
    """Run the scenario in one event loop, failing it past :data:`SCENARIO_BOUND_S`."""

    async def bounded() -> None:
        with anyio.fail_after(SCENARIO_BOUND_S):
            await scenario()

    anyio.run(bounded)


def start(group: Any, app: Any, exchange: Exchange, path: str, client: str = "10.0.0.1"):
    """Start the exchange's POST in the task group; the test drives its body and its stay."""
    scope = scope_of("POST", path, exchange.declared, client)
    group.start_soon(app, scope, exchange.receive, exchange.send)
