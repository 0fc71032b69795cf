"""A city's windows are built from the city's own checked obstacles, not checked again."""

from __future__ import annotations

import shapely

import planner.geometry.obstacles
import planner.problem.map_build
from planner.city.citymap import build_city
from planner.core.types import Bounds

BLOCKS = [shapely.box(x, y, x + 30, y + 30) for x in range(10, 380, 45) for y in range(10, 380, 45)]


def test_a_window_holds_the_city_s_obstacles_without_checking_them_again(monkeypatch):
    city = build_city(BLOCKS, bounds=(0, 0, 400, 400))
    calls = []
    checking = planner.geometry.obstacles.as_obstacles

    def counted(items):
        calls.append(1)
        return checking(items)

    monkeypatch.setattr(planner.problem.map_build, "as_obstacles", counted)
    window = city.submap(Bounds(0, 0, 200, 200))
    assert calls == []  # build_city checked them once
    whole = [o for o in window.world.obstacles if max(o.geometry.bounds) < 190]
    assert whole and all(any(o is c for c in city.obstacles) for o in whole)
