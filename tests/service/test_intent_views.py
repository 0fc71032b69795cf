"""The answers' JSON, written without the models, is exactly the models' dump of it."""

from __future__ import annotations

import orjson
import pytest

from planner import LocalFrame, build_map
from service.flows.intent_documents import IntentPath, StoredIntent
from service.flows.intent_views import airspace_json, airspace_of, response_json, response_of
from service.maps.cache import MapEntry
from service.schemas.intent_answers import IntentConflictOut
from service.utm import Circle, Volume

_GRID = build_map([], bounds=(0, 0, 200, 200))
GEOREFERENCED = MapEntry(
    "m", _GRID, LocalFrame(9.9937, 53.5511), False, b"", 0, 0, ground_altitude_w84_m=40.0
)
LOCAL = MapEntry("m", _GRID, None, False, b"", 0, 0)
T0 = 1_800_000_000.0
SQUARE = ((10.0, 10.0), (110.0, 10.0), (110.0, 110.0), (10.0, 110.0))
NOMINAL = (
    Volume(SQUARE, None, 20.0, 50.0, T0, T0 + 60.0),
    Volume((), Circle(100.0, 100.0, 12.5), 20.0, 50.0, T0 + 50.0, T0 + 90.25),
)
OFF_NOMINAL = (Volume(SQUARE, None, 0.0, 80.0, T0, T0 + 120.0),)
PATH = IntentPath(
    radius_m=0.5,
    safety_distance_m=1.0,
    times_s=(0.0, 30.0),
    points_m=((10.0, 10.0), (110.0, 110.0)),
    heights_m=(30.0, 35.0),
)
CONFLICT = IntentConflictOut(intent_id=None, priority=2, starts_at=T0, ends_at=T0 + 5.0)


def _intent(state: str, path: IntentPath | None) -> StoredIntent:
    return StoredIntent(
        intent_id="7f0c6a58-1c1e-4c5e-9a3e-4f3f3c1b2a10",
        owner="dispatch",
        departure_at=T0,
        expires_at=T0 + 120.0,
        volumes=NOMINAL,
        path=path,
        state=state,
        priority=1,
        version=3,
        ovn="ab" * 24,
        off_nominal_volumes=OFF_NOMINAL,
        reserved_m2s=1234.5,
    )


def _written(answer: dict) -> dict:
    return orjson.loads(orjson.dumps(answer))


CASES = [
    (entry, state, path)
    for entry in (GEOREFERENCED, LOCAL)
    for state in ("Accepted", "Nonconforming", "Contingent")
    for path in (PATH, None)
]


@pytest.mark.parametrize(("entry", "state", "path"), CASES)
def test_an_owners_answer_is_its_models_dump(entry, state, path):
    intent = _intent(state, path)
    answer = response_json(entry, "m", intent, [CONFLICT])
    model = response_of(entry, "m", intent, [CONFLICT])
    assert _written(answer) == model.model_dump(mode="json", by_alias=True)


@pytest.mark.parametrize(("entry", "state", "path"), CASES)
def test_the_airspace_anyone_sees_is_its_models_dump(entry, state, path):
    intent = _intent(state, path)
    model = airspace_of(entry, intent)
    assert _written(airspace_json(entry, intent)) == model.model_dump(mode="json", by_alias=True)


def test_a_contingent_intents_answer_takes_only_its_off_nominal_volumes():
    answer = response_json(GEOREFERENCED, "m", _intent("Contingent", PATH), [])
    assert answer["operational_intent"]["details"]["volumes"] == []
    assert len(answer["operational_intent"]["details"]["off_nominal_volumes"]) == 1
    assert len(answer["volumes"]) == 1
    assert answer["volumes"][0]["volume"]["outline_circle"] is None
