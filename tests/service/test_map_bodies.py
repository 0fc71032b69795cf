"""Map registration bodies: their own size limit, gzip, and the encodings refused."""

from __future__ import annotations

import gzip
import json

import pytest

from service.app.settings import Settings
from tests.service.conftest import running

# A map of 300 small huts: about 27 kB of JSON, over max_body_bytes below, under the map limit.
HUTS = [
    {"polygon": [[x, y], [x + 2, y], [x + 2, y + 2], [x, y + 2]]}
    for x in range(5, 295, 20)
    for y in range(5, 395, 20)
]
MAP = json.dumps({"bounds": [0, 0, 300, 400], "obstacles": HUTS}).encode()
GZIP = {"Content-Type": "application/json", "Content-Encoding": "gzip"}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    state = tmp_path_factory.mktemp("bodies")
    limits = {"max_body_bytes": 10_000, "max_map_body_bytes": 200_000}
    with running(state_dir=state, **limits) as ready:
        yield ready


def test_a_map_body_has_its_own_limit(client):
    assert len(MAP) > 10_000
    plain = client.post("/v1/maps", content=MAP, headers={"Content-Type": "application/json"})
    assert plain.status_code in (200, 201), plain.text
    as_plan = client.post("/v1/plan", content=MAP, headers={"Content-Type": "application/json"})
    assert as_plan.status_code == 413 and as_plan.json()["code"] == "body_too_large"


def test_a_gzip_body_registers_the_same_map(client):
    plain = client.post("/v1/maps", content=MAP, headers={"Content-Type": "application/json"})
    packed = client.post("/v1/maps", content=gzip.compress(MAP), headers=GZIP)
    assert packed.status_code in (200, 201), packed.text
    assert packed.json()["map_id"] == plain.json()["map_id"]


def test_a_gzip_body_that_inflates_past_the_limit_is_413(client):
    bomb = gzip.compress(b'{"bounds": [0, 0, 10, 10], "obstacles": [' + b" " * 5_000_000 + b"]}")
    assert len(bomb) < 10_000
    answer = client.post("/v1/maps", content=bomb, headers=GZIP)
    assert answer.status_code == 413 and "200000 bytes" in answer.json()["detail"]
    small = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
    padded = json.dumps(small).encode()[:-1] + b" " * 20_000 + b"}"
    plan = client.post("/v1/plan", content=gzip.compress(padded), headers=GZIP)
    assert plan.status_code == 413  # every route's limit holds for the inflated body


def test_other_encodings_are_refused(client):
    brotli = client.post("/v1/maps", content=MAP, headers={**GZIP, "Content-Encoding": "br"})
    assert brotli.status_code == 415 and brotli.json()["code"] == "unsupported_media_type"
    broken = client.post("/v1/maps", content=gzip.compress(MAP)[:-20], headers=GZIP)
    assert broken.status_code == 400, broken.text
    garbage = client.post("/v1/maps", content=b"not gzip at all", headers=GZIP)
    assert garbage.status_code == 400, garbage.text


def test_a_map_may_hold_as_many_obstacles_as_a_city_is_allowed(client):
    # the schema's ceiling (OpenAPI maxItems) does not refuse a city the settings allow
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    allowed = Settings().max_city_obstacles
    assert schemas["LocalMap"]["properties"]["obstacles"]["maxItems"] >= allowed
    assert schemas["GeoJSONMap"]["properties"]["features"]["maxItems"] >= allowed
