"""The one base of the sync and async clients: request bodies, answers, errors, retry policy.

The clients only send; everything else is here once. A :class:`Call` says what to send and how
to read a good answer; :meth:`BaseClient.read_answer` turns any other answer into the typed error
(a problem's code class, :class:`~clients.errors.ResponseError` otherwise), and
:meth:`BaseClient.retry_delay_s` decides whether a transport failure is tried again: only
failures to connect (the request never reached the service), never a timeout after sending and
never an answer, whatever its status.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import httpx

from clients.errors import (
    ConnectError,
    RequestTimeoutError,
    ResponseError,
    TransportError,
)
from clients.exports import Export
from clients.map_results import MapDocument, MapSummary
from clients.plan_bodies import (
    PlanOptions,
    Point,
    map_reference,
    plan_body,
    planner_settings,
    point_json,
)
from clients.problem_lookup import error_for_problem
from clients.results import BatchResult, Plan, Problem

__all__ = [
    "DEFAULT_RETRIES",
    "DEFAULT_TIMEOUT",
    "EXPORT_FORMATS",
    "BaseClient",
    "Call",
    "PlanOptions",
    "Point",
    "answer_json",
    "map_reference",
    "plan_body",
    "planner_settings",
    "point_json",
]

T = TypeVar("T")

DEFAULT_TIMEOUT = httpx.Timeout(60.0, connect=5.0)  # a plan's deadline is 10 s; batches are longer
DEFAULT_RETRIES = 2
EXPORT_FORMATS = ("geojson", "qgc_plan", "wpl")
_RETRYABLE = (httpx.ConnectError, httpx.ConnectTimeout)
_PROBLEM_TYPES = ("application/problem+json", "application/json")


@dataclass(frozen=True)
class Call(Generic[T]):
    """One request: method, path, JSON body, and how to read a successful answer."""

    method: str
    path: str
    read: Callable[[httpx.Response], T]
    body: Mapping[str, Any] | None = None
    also_ok: tuple[int, ...] = ()  # statuses read as answers, not raised (503 of /readyz)


def answer_json(response: httpx.Response) -> Any:
    """The JSON body of an answer; a body that is not JSON is a ResponseError."""
    try:
        return response.json()
    except ValueError as error:
        raise ResponseError(
            f"{response.request.url.path} answered {response.status_code} with a body that is "
            "not JSON",
            response.status_code,
        ) from error


class BaseClient:
    """Configuration and the request/answer logic shared by both clients."""

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        timeout: float | httpx.Timeout = DEFAULT_TIMEOUT,
        *,
        retries: int = DEFAULT_RETRIES,
        backoff_s: float = 0.25,
    ) -> None:
        if retries < 0:
            raise ValueError("retries must be >= 0")
        self.base_url = base_url.rstrip("/")
        self.timeout = timeout if isinstance(timeout, httpx.Timeout) else httpx.Timeout(timeout)
        self.retries = retries
        self.backoff_s = backoff_s
        self._api_key = api_key

    def headers(self) -> dict[str, str]:
        """Headers sent with every request (the API key, when there is one)."""
        headers = {"Accept": "application/json, application/problem+json"}
        if self._api_key:
            headers["X-API-Key"] = self._api_key
        return headers

    def retry_delay_s(self, error: httpx.TransportError, attempt: int) -> float | None:
        """Seconds to wait before trying again after ``error``, or None to give up.

        Only failures to connect are retried, ``retries`` times, with a doubling delay.
        """
        if not isinstance(error, _RETRYABLE) or attempt >= self.retries:
            return None
        return float(self.backoff_s * 2**attempt)

    @staticmethod
    def transport_error(error: httpx.TransportError) -> TransportError:
        """The client's error for an httpx transport failure (raise it ``from error``)."""
        if isinstance(error, httpx.TimeoutException):
            return RequestTimeoutError(f"timed out: {type(error).__name__}: {error}")
        if isinstance(error, httpx.ConnectError):
            return ConnectError(f"could not connect: {error}")
        return TransportError(f"{type(error).__name__}: {error}")

    @staticmethod
    def raise_for_answer(response: httpx.Response) -> None:
        """Raise the typed error of a non-2xx answer; return on 2xx."""
        if response.is_success:
            return
        media_type = response.headers.get("content-type", "").split(";")[0].strip()
        if media_type in _PROBLEM_TYPES:
            data = answer_json(response)
            if isinstance(data, dict) and "code" in data:
                raise error_for_problem(Problem.from_json({"status": response.status_code, **data}))
        raise ResponseError(
            f"{response.request.url.path} answered {response.status_code} without a problem body",
            response.status_code,
        )

    def read_answer(self, call: Call[T], response: httpx.Response) -> T:
        """The typed result of ``call``'s answer, or its typed error."""
        if response.status_code not in call.also_ok:
            self.raise_for_answer(response)
        return call.read(response)

    # --- the calls: one per endpoint ---------------------------------------------------------

    def plan_call(self, start: Point, goal: Point, **options: Any) -> Call[Plan]:
        """``POST /v1/plan`` with the JSON answer (``options``: those of :func:`plan_body`)."""
        body = plan_body(start, goal, PlanOptions(**options))
        return Call("POST", "/v1/plan", lambda r: Plan.from_json(answer_json(r)), body)

    def export_call(self, format: str, start: Point, goal: Point, **options: Any) -> Call[Export]:
        """``POST /v1/plan`` answered in an export format."""
        if format not in EXPORT_FORMATS:
            raise ValueError(f"format must be one of {', '.join(EXPORT_FORMATS)}, not {format!r}")
        body = plan_body(start, goal, PlanOptions(format=format, **options))

        def read(response: httpx.Response) -> Export:
            media_type = response.headers.get("content-type", "").split(";")[0].strip()
            return Export(format, media_type, response.content)

        return Call("POST", "/v1/plan", read, body)

    def batch_call(
        self,
        pairs: Iterable[tuple[Point, Point] | Mapping[str, Any]],
        *,
        map: Mapping[str, Any] | None = None,
        map_id: str | None = None,
        algorithm: str | None = None,
        uav: Mapping[str, Any] | None = None,
        planner: Mapping[str, Any] | None = None,
    ) -> Call[BatchResult]:
        """``POST /v1/plan/batch``; a pair is ``(start, goal)`` or ``{"start", "goal", "id"}``."""
        body = map_reference(map, map_id)
        body["pairs"] = [
            dict(pair)
            if isinstance(pair, Mapping)
            else {"start": point_json(pair[0], "start"), "goal": point_json(pair[1], "goal")}
            for pair in pairs
        ]
        body.update(planner_settings(algorithm, planner))
        if uav:
            body["uav"] = dict(uav)
        return Call("POST", "/v1/plan/batch", lambda r: BatchResult.from_json(answer_json(r)), body)

    def register_map_call(self, map: Mapping[str, Any]) -> Call[MapSummary]:
        """``POST /v1/maps``: ``created`` tells a new map (201) from a known one (200)."""

        def read(response: httpx.Response) -> MapSummary:
            return MapSummary.from_json(answer_json(response), created=response.status_code == 201)

        return Call("POST", "/v1/maps", read, dict(map))

    def get_map_call(self, map_id: str) -> Call[MapDocument]:
        """``GET /v1/maps/{map_id}``."""
        return Call("GET", f"/v1/maps/{map_id}", lambda r: MapDocument.from_json(answer_json(r)))

    def ready_call(self) -> Call[bool]:
        """``GET /readyz``: True once the service's kernels are warm, False while not yet."""
        return Call("GET", "/readyz", lambda r: r.status_code == 200, also_ok=(503,))
