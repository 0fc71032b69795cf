"""Property test over the OpenAPI schema: no 5xx and no response that breaks the schema."""

from __future__ import annotations

import collections
import itertools
import time

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.config import OperationConfig
from schemathesis.python import asgi
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from service.app.settings import Settings
from service.main import create_app

# Small limits keep generated maps cheap; the checks are about answers, not about scale. The
# intents the linked walk keeps stay active for an hour (their flights take 9 s), so a walk on
# a slow machine still finds them to release: the release's answer must not race the clock.
APP = create_app(
    Settings(
        max_cells=40_000,
        max_vertices=5_000,
        max_batch_size=5,
        planning_deadline_s=2.0,
        intent_margin_s=3_600.0,
    )
)
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)
# A subscription on a registered map never ends by itself (it waits for changes), so the
# transport keeps what a stream sent before its read timeout; its first event leaves at once.
# At the default 10 s, four such streams took 40 s of the run.
schema.config.operations.operations.append(
    OperationConfig.from_dict(
        {"include-path-regex": "/subscriptions/stream$", "request-timeout": 2.0}
    )
)

CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
]


@pytest.fixture(scope="module", autouse=True)
def ready():
    # /readyz is 503 until the kernels are warm, as documented; fuzz the warm service. The app's
    # lifespan (its state store among the rest) stays up while the cases run.
    with asgi.get_client(APP) as client:
        deadline = time.monotonic() + 120
        while client.get("/readyz").status_code != 200:
            assert time.monotonic() < deadline
            time.sleep(0.02)
        yield


@schema.parametrize()
@settings(
    max_examples=int(__import__("os").environ.get("SKYROUTE_FUZZ_EXAMPLES", "25")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
    + [HealthCheck.data_too_large],
)
def test_api_answers_conform_to_its_schema(case):
    case.call_and_validate(checks=CHECKS)


# The stateful run follows the document's links (a map, then intents on it, then their release).
# Random maps and paths are almost never valid, so the chain starts from real ones: each map
# POST becomes a small map of its own (a new one each time, so that every run of a scenario
# meets the same answers: 201, never 200 for a map an earlier scenario made), and each intent
# POST on a registered map a straight flight across it, both picked by the generated body.
SMALL_MAP_SIDES_M = (40, 60, 80)


class LinkedWorkflow(schema.as_state_machine()):  # type: ignore[misc]
    statuses: collections.Counter[tuple[str, str, int]] = collections.Counter()
    maps_made = itertools.count()

    def before_call(self, case):
        pick = len(repr(case.body))
        if case.method == "POST" and case.path == "/v1/maps":
            side = SMALL_MAP_SIDES_M[pick % 3]
            block = [[15, 15], [25, 15], [25, 25], [15, 25]]
            own = {"id": f"block-{next(self.maps_made)}", "polygon": block}
            case.body = {"bounds": [0, 0, side, side], "obstacles": [own]}
        elif case.path.endswith("/intents") and case.method == "POST":
            if len(str(case.path_parameters.get("map_id", ""))) == 64:
                y = 5.0 + 2.0 * (pick % 4)
                case.body = {"waypoints": [{"x": 2, "y": y, "t": 0}, {"x": 38, "y": y, "t": 9}]}

    def after_call(self, response, case):
        self.statuses[(case.method, case.path, response.status_code)] += 1

    def validate_response(self, response, case, additional_checks=None, **kwargs):
        case.validate_response(response, checks=CHECKS)


def test_linked_calls_conform_to_the_schema():
    LinkedWorkflow.run(
        settings=settings(
            max_examples=30,  # issue 20's routes (GET one, PUT, query) share the walk
            stateful_step_count=6,
            deadline=None,
            derandomize=True,
            suppress_health_check=list(HealthCheck),
        )
    )
    seen = {(method, path, status) for method, path, status in LinkedWorkflow.statuses}
    intents = "/v1/airspace/{map_id}/intents"
    # a link was followed: intents kept on a registered map. Which other links the walk takes
    # depends on what earlier tests left in the app's store (run alone, it reads no map back),
    # so the map's read link and the intent's release link are followed by hand below.
    assert ("POST", intents, 201) in seen


def _operation(document, operation_id):
    for path, methods in document["paths"].items():
        for method, operation in methods.items():
            if operation.get("operationId") == operation_id:
                return method.upper(), path
    raise AssertionError(f"no operation {operation_id}")


def _followed(client, document, link, body):
    """Call the operation ``link`` names with the parameters it takes from ``body``."""
    path_values, query = {}, {}
    for name, expression in link["parameters"].items():
        value = body[expression.removeprefix("$response.body#/")]
        where, _, key = name.rpartition(".")
        (query if where == "query" else path_values)[key] = value
    method, template = _operation(document, link["operationId"])
    return method, client.request(method, template.format(**path_values), params=query)


def test_the_read_link_of_a_new_map_reads_it():
    with asgi.get_client(APP) as client:
        document = client.get("/openapi.json").json()
        link = document["paths"]["/v1/maps"]["post"]["responses"]["201"]["links"]["GetMap"]
        square = {"bounds": [0, 0, 70, 70], "obstacles": []}
        created = client.post("/v1/maps", json=square)
        assert created.status_code == 201, created.text
        method, read = _followed(client, document, link, created.json())
        assert (method, read.status_code) == ("GET", 200)
        assert read.json()["map_id"] == created.json()["map_id"]
        schema["/v1/maps/{map_id}"]["GET"].validate_response(read)


def test_the_release_link_of_a_new_intent_releases_it():
    with asgi.get_client(APP) as client:
        document = client.get("/openapi.json").json()
        post = document["paths"]["/v1/airspace/{map_id}/intents"]["post"]
        link = post["responses"]["201"]["links"]["ReleaseIntent"]
        square = {"bounds": [0, 0, 60, 60], "obstacles": []}
        map_id = client.post("/v1/maps", json=square).json()["map_id"]
        flight = {"waypoints": [{"x": 2, "y": 30, "t": 0}, {"x": 58, "y": 30, "t": 14}]}
        created = client.post(f"/v1/airspace/{map_id}/intents", json=flight)
        assert created.status_code == 201, created.text
        method, released = _followed(client, document, link, created.json())
        assert (method, released.status_code) == ("DELETE", 204)
        assert client.get(f"/v1/airspace/{map_id}/intents").json()["intents"] == []
