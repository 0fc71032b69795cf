"""The plan request's body: only what differs from the service's defaults, zone terms included."""

import pytest

from clients import SkyrouteClient
from clients.plan_bodies import PlanOptions, plan_body


def test_the_zone_terms_go_into_the_body_only_when_given():
    options = PlanOptions(map_id="demo", departure_at=1_900_000_000, authorizations=["EDR-7"])
    assert plan_body((8, 8), (392, 388), options) == {
        "map_id": "demo",
        "start": [8.0, 8.0],
        "goal": [392.0, 388.0],
        "departure_at": 1_900_000_000.0,
        "authorizations": ["EDR-7"],
    }
    assert "departure_at" not in plan_body((8, 8), (9, 9), PlanOptions(map_id="demo"))


def test_an_unknown_option_is_refused_before_anything_is_sent():
    client = SkyrouteClient("http://127.0.0.1:9")
    with pytest.raises(TypeError, match="departure"):
        client.plan_call((8, 8), (9, 9), map_id="demo", departure=5)


def test_a_plan_with_the_zone_terms_reaches_the_service(sky_client):
    plan = sky_client.plan((8, 8), (392, 388), map_id="demo", departure_at=1_900_000_000)
    assert plan.reached
