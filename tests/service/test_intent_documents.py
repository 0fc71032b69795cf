"""Issue 20's stored intents: version 2 documents strictly, version 1 ones still readable."""

from __future__ import annotations

import json

import pytest

from service.flows.intent_documents import (
    V1_HEIGHT_M,
    V1_OVN,
    IntentPath,
    StoredIntent,
    UnreadableIntentError,
    decode,
    encode,
    record_of,
)
from service.flows.intent_states import allowed, next_version
from service.problems.intent_errors import InvalidStateTransitionError
from service.utm import Circle, Volume, VolumeSettings, first_conflict

SETTINGS = VolumeSettings()
DISC = Volume((), Circle(50.0, 50.0, 10.0), 20.0, 40.0, 100.0, 200.0)
BOX = Volume(((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)), None, 0.0, 30.0, 150.0, 250.0)


def _intent(**changes):
    fields = {
        "intent_id": "a",
        "owner": "ops",
        "departure_at": 100.0,
        "expires_at": 200.0,
        "volumes": (DISC,),
        "ovn": "o" * 32,
        "priority": 3,
        "state": "Activated",
    }
    return StoredIntent(**{**fields, **changes})


def test_a_version_2_document_comes_back_as_it_went():
    path = IntentPath(0.5, 0.6, (0.0, 10.0), ((40.0, 50.0), (60.0, 50.0)), (30.0, 35.0))
    intent = _intent(path=path, off_nominal_volumes=(BOX,), state="Nonconforming", version=4)
    assert decode(encode(intent), SETTINGS) == intent
    record = record_of(intent)
    assert record.ovn == intent.ovn and record.owner == "ops" and record.expires_at_s == 200.0
    assert (record.extent.min_x, record.extent.max_x) == (-0.5, 60.5)  # both sets of volumes


@pytest.mark.parametrize(
    "change",
    [
        {"state": "Ended"},
        {"priority": 1.5},
        {"version": True},
        {"volumes": [{"circle": [0, 0, 1], "lower_m": 5, "upper_m": 1, "start_s": 0, "end_s": 1}]},
        {"volumes": [], "off_nominal_volumes": []},
        {"ovn": ""},
        {"document_version": 3},
        {"expires_at": 1e300},
        # read in bulk, every number's type is still checked (nested lists, bools, strings)
        {
            "volumes": [
                {
                    "outline": [[0, 0], [1, [0]], [0, 1]],
                    "lower_m": 0,
                    "upper_m": 1,
                    "start_s": 0,
                    "end_s": 1,
                }
            ]
        },
        {
            "volumes": [
                {
                    "outline": [[0, 0], [1, 0], [0, 1]],
                    "lower_m": [0],
                    "upper_m": 1,
                    "start_s": 0,
                    "end_s": 1,
                }
            ]
        },
        {
            "volumes": [
                {
                    "outline": [[0, 0], [True, 0], [0, 1]],
                    "lower_m": 0,
                    "upper_m": 1,
                    "start_s": 0,
                    "end_s": 1,
                }
            ]
        },
        {
            "volumes": [
                {
                    "outline": [[0, 0], [1, 0], [0, "1"]],
                    "lower_m": 0,
                    "upper_m": 1,
                    "start_s": 0,
                    "end_s": 1,
                }
            ]
        },
        {
            "volumes": [
                {
                    "outline": [[0, 0], [1, 0], [0, 10**400]],
                    "lower_m": 0,
                    "upper_m": 1,
                    "start_s": 0,
                    "end_s": 1,
                }
            ]
        },
        {
            "path": {
                "radius_m": 0.5,
                "safety_distance_m": 0.6,
                "times_s": [[0], 10],
                "points_m": [[40, 50], [60, 50]],
                "heights_m": [30, 35],
            }
        },
        {
            "path": {
                "radius_m": 0.5,
                "safety_distance_m": 0.6,
                "times_s": [0, 10],
                "points_m": [[40, 50], 60],
                "heights_m": [30, 35],
            }
        },
    ],
)
def test_a_version_2_document_out_of_shape_is_unreadable(change):
    document = json.loads(encode(_intent()))
    with pytest.raises(UnreadableIntentError):
        decode(json.dumps({**document, **change}).encode(), SETTINGS)


def test_a_version_1_document_gets_volumes_from_its_path():
    old = {
        "intent_id": "old",
        "departure_at": 100.0,
        "expires_at": 160.0,
        "radius_m": 0.5,
        "safety_distance_m": 0.6,
        "times_s": [0, 30],
        "points_m": [[0, 0], [90, 0]],
    }
    intent = decode(json.dumps(old).encode(), SETTINGS)
    assert (intent.owner, intent.version, intent.state, intent.priority, intent.ovn) == (
        "anonymous",
        1,
        "Accepted",
        0,
        V1_OVN,
    )
    assert intent.path is not None and set(intent.path.heights_m) == {V1_HEIGHT_M}
    assert intent.volumes and max(v.end_s for v in intent.volumes) == 160.0
    assert min(v.start_s for v in intent.volumes) == 100.0 - SETTINGS.time_uncertainty_s
    assert record_of(intent).ovn is None  # the store kept none for it


def test_states_change_as_f3548_allows_and_each_change_is_a_new_version():
    accepted = _intent(state="Accepted", version=1)
    active = next_version(accepted, "Activated", None, None)
    assert (active.version, active.state, active.priority) == (2, "Activated", 3)
    assert active.ovn != accepted.ovn
    lost = next_version(active, "Contingent", None, 7)
    assert lost.airspace == (DISC,) and lost.priority == 7  # what it took, now off-nominal
    with pytest.raises(InvalidStateTransitionError):
        next_version(lost, "Activated", None, None)
    states = ("Accepted", "Activated", "Nonconforming", "Contingent")
    table = {(a, b) for a in states for b in states if allowed(a, b)}
    assert table == {
        ("Accepted", "Accepted"),
        ("Accepted", "Activated"),
        ("Activated", "Activated"),
        ("Activated", "Nonconforming"),
        ("Activated", "Contingent"),
        ("Nonconforming", "Nonconforming"),
        ("Nonconforming", "Activated"),
        ("Nonconforming", "Contingent"),
        ("Contingent", "Contingent"),
    }


def test_a_read_intent_makes_its_shapes_only_when_a_check_needs_them():
    """Decoding keeps boxes, not shapes (memory and time); a check makes them, same answer."""
    apart = Volume(((40.0, 0.0), (50.0, 0.0), (50.0, 10.0)), None, 0.0, 30.0, 150.0, 250.0)
    read = decode(encode(_intent(volumes=(BOX, apart, DISC))), SETTINGS)
    polygons = [v for v in read.volumes if v.circle is None]
    assert [v._shape for v in polygons] == [None, None]
    assert [v.box for v in polygons] == [BOX.box, apart.box]
    touching = Volume(((10.0, 2.0), (20.0, 2.0), (20.0, 8.0)), None, 10.0, 20.0, 160.0, 170.0)
    hit = first_conflict((touching,), read.volumes)
    assert hit == first_conflict((touching,), (BOX, apart, DISC))
    assert hit is not None and (hit.mine, hit.theirs) == (0, 0)
    assert read.volumes[0]._shape is not None and read.volumes[1]._shape is None  # apart: unmet
