"""The service inside this process: its app on a portal thread, reached through a sync transport.

``skyroute plan`` without ``--url`` plans through the very app that ``skyroute serve`` runs, so
the answers, the errors and their codes are the same in-process as over HTTP.

>>> with InProcessService() as service, service.client() as client:  # doctest: +SKIP
...     client.plan((8, 8), (392, 388), map_id="demo").reached
True
"""

from __future__ import annotations

import time
from contextlib import AbstractContextManager, ExitStack
from types import TracebackType
from typing import Any

import anyio.from_thread
import httpx

from clients.sync import SkyrouteClient

__all__ = ["INPROCESS_URL", "InProcessService", "PortalTransport"]

INPROCESS_URL = "http://skyroute.inprocess"


class PortalTransport(httpx.BaseTransport):
    """A sync httpx transport that hands each request to an ASGI app on a portal's event loop."""

    def __init__(self, portal: anyio.from_thread.BlockingPortal, app: Any) -> None:
        self._portal = portal
        self._asgi = httpx.ASGITransport(app=app)

    async def _roundtrip(self, request: httpx.Request) -> httpx.Response:
        response = await self._asgi.handle_async_request(request)
        content = await response.aread()
        return httpx.Response(response.status_code, headers=response.headers, content=content)

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        """Send ``request`` to the app and wait for its whole answer."""
        return self._portal.call(self._roundtrip, request)


class InProcessService(AbstractContextManager["InProcessService"]):
    """A new app (``service.main.create_app``) with its lifespan running, for this process only.

    ``settings`` are keyword arguments of ``service.settings.Settings``.
    """

    def __init__(self, **settings: Any) -> None:
        self._settings = settings
        self._stack = ExitStack()
        self.app: Any = None
        self.portal: anyio.from_thread.BlockingPortal | None = None

    def __enter__(self) -> InProcessService:
        from service.main import create_app  # the one place the CLI reaches into the service
        from service.settings import Settings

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
