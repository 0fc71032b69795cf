"""The service inside this process: its app on a portal thread, reached through a sync transport.

``skyroute plan`` without ``--url`` plans through the very app that ``skyroute serve`` runs, so
the answers, the errors and their codes are the same in-process as over HTTP.

>>> with InProcessService() as service, service.client() as client:  # doctest: +SKIP
...     client.plan((8, 8), (392, 388), map_id="demo").reached
True
"""

from __future__ import annotations

import concurrent.futures
import queue
import time
from collections.abc import Iterator
from contextlib import AbstractContextManager, ExitStack
from types import TracebackType
from typing import Any

import anyio.from_thread
import httpx

from clients.sync import SkyrouteClient

__all__ = ["INPROCESS_URL", "InProcessService", "PortalTransport"]

INPROCESS_URL = "http://skyroute.inprocess"


class _QueueStream(httpx.SyncByteStream):
    """The body of an in-process answer, chunk by chunk as the app sends it."""

    def __init__(self, chunks: queue.Queue[bytes | BaseException | None], close: Any) -> None:
        self._chunks = chunks
        self._close = close

    def __iter__(self) -> Iterator[bytes]:
        while (chunk := self._chunks.get()) is not None:
            if isinstance(chunk, BaseException):
                raise httpx.ReadError(f"the in-process app failed: {chunk!r}") from chunk
            yield chunk

    def close(self) -> None:
        """Tell the app the client went away (it stops a stream's work)."""
        self._close()


class PortalTransport(httpx.BaseTransport):
    """A sync httpx transport that runs each request through an ASGI app on a portal's loop.

    The answer streams: its body arrives chunk by chunk (Server-Sent Events as they are made),
    and closing it is a disconnect for the app.
    """

    def __init__(self, portal: anyio.from_thread.BlockingPortal, app: Any) -> None:
        self._portal = portal
        self._app = app

    def _scope(self, request: httpx.Request) -> dict[str, Any]:
        return {
            "type": "http",
            "asgi": {"version": "3.0"},
            "http_version": "1.1",
            "method": request.method,
            "scheme": request.url.scheme,
            "path": request.url.path,
            "raw_path": request.url.raw_path.split(b"?")[0],
            "query_string": request.url.query,
            "root_path": "",
            "headers": [(k.lower(), v) for k, v in request.headers.raw],
            "client": ("127.0.0.1", 0),
            "server": (request.url.host, request.url.port or 80),
        }

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        """Start the app on ``request``; return as soon as it starts its answer."""
        body = request.read()
        chunks: queue.Queue[bytes | BaseException | None] = queue.Queue()
        started: concurrent.futures.Future[tuple[int, list[tuple[bytes, bytes]]]] = (
            concurrent.futures.Future()
        )
        events: dict[str, Any] = {}  # "sent": the body was received; "gone": the disconnect

        async def receive() -> dict[str, Any]:
            if not events.get("sent"):
                events["sent"] = True
                return {"type": "http.request", "body": body, "more_body": False}
            await events["gone"].wait()
            return {"type": "http.disconnect"}

        async def send(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                started.set_result((message["status"], list(message.get("headers", []))))
            elif message["type"] == "http.response.body":
                if message.get("body"):
                    chunks.put(message["body"])
                if not message.get("more_body", False):
                    chunks.put(None)

        async def run() -> None:
            events["gone"] = anyio.Event()
            try:
                await self._app(self._scope(request), receive, send)
            except BaseException as error:  # noqa: BLE001 (handed to the reader, not swallowed)
                if not started.done():
                    started.set_exception(error)
                chunks.put(error)
                raise
            finally:
                chunks.put(None)

        def close() -> None:
            if "gone" in events:
                self._portal.call(events["gone"].set)

        self._portal.start_task_soon(run)
        status, headers = started.result()
        return httpx.Response(status, headers=headers, stream=_QueueStream(chunks, close))


class InProcessService(AbstractContextManager["InProcessService"]):
    """A new app (``service.main.create_app``) with its lifespan running, for this process only.

    ``settings`` are keyword arguments of ``service.app.settings.Settings``.
    """

    def __init__(self, **settings: Any) -> None:
        self._settings = settings
        self._stack = ExitStack()
        self.app: Any = None
        self.portal: anyio.from_thread.BlockingPortal | None = None

    def __enter__(self) -> InProcessService:
        from service.app.settings import Settings
        from service.main import create_app  # the one place the CLI reaches into the service

        self.app = create_app(Settings(**self._settings))
        self.portal = self._stack.enter_context(anyio.from_thread.start_blocking_portal())
        lifespan = self.app.router.lifespan_context(self.app)
        self._stack.enter_context(self.portal.wrap_async_context_manager(lifespan))
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self._stack.close()

    @property
    def transport(self) -> PortalTransport:
        """A new sync transport into the app."""
        assert self.portal is not None, "use InProcessService as a context manager"
        return PortalTransport(self.portal, self.app)

    def client(self, api_key: str | None = None) -> SkyrouteClient:
        """A :class:`~clients.SkyrouteClient` of this app."""
        return SkyrouteClient(INPROCESS_URL, api_key, transport=self.transport, retries=0)

    def wait_ready(self, timeout_s: float = 120.0) -> None:
        """Block until the planner's kernels are warm (``/readyz``), at most ``timeout_s``."""
        with self.client() as client:
            deadline = time.monotonic() + timeout_s
            while not client.ready():
                if time.monotonic() > deadline:
                    raise TimeoutError(f"the service was not ready after {timeout_s:.0f} s")
                time.sleep(0.05)
