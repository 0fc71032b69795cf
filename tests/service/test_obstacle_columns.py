"""A local map's obstacles made from columns are the ones its model describes, field by field."""

from __future__ import annotations

import math

import shapely

from planner import ObstacleKind, read_periods
from service.maps.obstacle_columns import obstacle_columns, obstacles_of
from service.schemas import LocalMap

SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]
HOLE = [[2, 2], [4, 2], [4, 4], [2, 4]]
PERIOD = {"start": 0, "end": 60}
MAP = {
    "bounds": [0, 0, 100, 100],
    "default_height_m": 25,
    "obstacles": [
        {"id": "tower", "polygon": SQUARE, "height_m": 40, "min_height_m": 5},
        {"polygon": [[20, 20], [30, 20], [25, 28]]},  # no id, no height: the default
        {"id": "yard", "polygon": SQUARE, "holes": [HOLE]},
        {
            "id": "zone",
            "kind": "no_fly",
            "polygon": [[50, 50], [60, 50], [60, 60]],
            "floor_m": 10,
            "ceiling_m": 80,
            "active": [PERIOD],
        },
        {
            "id": "ü名\u0000",
            "kind": "soft",
            "polygon": [[70, 70], [80, 70], [80, 80]],
            "weight": 2.5,
        },
    ],
}


def test_obstacles_from_columns_are_the_models():
    local = LocalMap.model_validate(MAP)
    columns = obstacle_columns(local)
    made = obstacles_of(columns, 25.0)
    assert [o.id for o in made] == ["tower", "1", "yard", "zone", "ü名\u0000"]
    assert [o.kind for o in made] == [
        ObstacleKind.BUILDING,
        ObstacleKind.BUILDING,
        ObstacleKind.BUILDING,
        ObstacleKind.NO_FLY,
        ObstacleKind.SOFT,
    ]
    assert [(o.base_m, o.top_m) for o in made] == [
        (5.0, 40.0),
        (0.0, 25.0),
        (0.0, 25.0),
        (10.0, 80.0),
        (0.0, math.inf),
    ]
    assert made[2].geometry.equals(shapely.Polygon(SQUARE, [HOLE]))
    assert made[1].geometry.equals(shapely.Polygon([[20, 20], [30, 20], [25, 28]]))
    assert made[3].active == read_periods([PERIOD], "zone") and made[0].active == ()
    assert [o.weight for o in made] == [0.0, 0.0, 0.0, 0.0, 2.5]
    assert columns.vertex_count == 4 + 3 + 4 + 4 + 3 + 3


def test_a_map_without_obstacles_has_none():
    local = LocalMap.model_validate({"bounds": [0, 0, 10, 10], "obstacles": []})
    assert obstacles_of(obstacle_columns(local), math.inf) == []
