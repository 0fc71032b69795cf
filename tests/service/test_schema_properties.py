"""Property test over the OpenAPI schema: no 5xx and no response that breaks the schema."""

from __future__ import annotations

import time

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.python import asgi
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from service.app.settings import Settings
from service.main import create_app

# Small limits keep generated maps cheap; the checks are about answers, not about scale.
APP = create_app(
    Settings(max_cells=40_000, max_vertices=5_000, max_batch_size=5, planning_deadline_s=2.0)
)
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)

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
