"""The safe intervals of the time-aware search: exact on a tiny grid, resolved only when asked.

A cell far from every swept path is clear without work; a search that outgrows its interval
room finds the same path; the endpoints' cells fit however many intervals they have.
"""

import math

import pytest

import planner.timed.search
from planner import NoSafePlanError, Track, build_map, plan
from planner.moving.movers import MoverPack
from planner.tests.timed.search_alone import CORRIDOR, REQUIRED, search_alone


def test_safe_intervals_are_exact_on_a_tiny_grid():
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.timed.intervals import resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 3, 1), 1.0)
    # along y = 0.5 at 1 m/s from x = -5: centre (1.5, 0.5) is within 1.6 m for |x - 1.5| < 1.6
    mover = Track.constant_velocity("m", 0.5, 0.0, (-5.0, 0.5), (1.0, 0.0))
    found = safe_intervals(MoverPack.of([mover], REQUIRED), grid, 0.0, 0.0)
    cell = 1 * 5 + 2  # padded (1, 2): the middle cell
    assert found.status.tolist() == [0] * 15  # nothing is computed before it is asked for
    status = resolve(cell, 0, 1, found.arrays())
    assert status == 1 and found.status[cell] == 1
    lo, hi = found.records[status - 1]
    assert found.lower[lo:hi].tolist() == pytest.approx([0.0, 6.5 + 1.6], abs=1e-5)
    assert found.upper[lo:hi].tolist() == pytest.approx([6.5 - 1.6, math.inf], abs=1e-5)
    assert found.cells[lo:hi].tolist() == [cell, cell]
    assert found.masks[status - 1].tolist() == [1, 1]  # it passes through: edge and near mover
    assert found.status.tolist().count(0) == 14  # only that cell was resolved


def test_cells_far_from_every_swept_path_are_clear_without_work():
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.moving.pieces import BLOCK
    from planner.timed.intervals import CLEAR, resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 64, 64), 1.0)
    # along y = 4.5 for 20 s: it never comes near the top half of the map
    mover = Track.from_samples("m", 0.5, [(0.0, (0.0, 4.5)), (20.0, (60.0, 4.5))])
    found = safe_intervals(MoverPack.of([mover], REQUIRED), grid, 0.0, 6.0)
    blocks = found.blocks.reshape(64 // BLOCK, 64 // BLOCK)
    assert blocks[:2].all() and not blocks[4:].any()
    far = (40 + 1) * 66 + 10 + 1
    assert resolve(far, 40, 10, found.arrays()) == CLEAR
    assert found.count == 0
    near = (4 + 1) * 66 + 30 + 1
    assert resolve(near, 4, 30, found.arrays()) == 1  # on its path: intervals
    assert found.count == 2


def test_a_search_that_outgrows_its_interval_room_finds_the_same_path(monkeypatch):
    import functools

    city = build_map(CORRIDOR, bounds=(0, 0, 40, 11), resolution=0.5)
    tracks = [
        Track.constant_velocity(f"m{k}", 0.5, 0.0, (8.0 + 6 * k, -2.0), (0.0, 1.0 + k / 3))
        for k in range(5)
    ]
    roomy = search_alone(city, (2.0, 5.5), (38.0, 5.5), tracks)
    cramped = functools.partial(planner.timed.search.safe_intervals, room=2)
    monkeypatch.setattr(planner.timed.search, "safe_intervals", cramped)
    tight = search_alone(city, (2.0, 5.5), (38.0, 5.5), tracks)
    assert tight.path.points.tolist() == roomy.path.points.tolist()
    assert tight.path.times_s.tolist() == roomy.path.times_s.tolist()
    assert tight.expanded_nodes == roomy.expanded_nodes


def test_the_endpoint_cells_fit_however_many_intervals_they_have():
    """The endpoints are resolved before the kernel checks its room: even a tiny room holds them.

    A mover that passes the start cell again and again gives that cell one safe interval per
    pass: 600 here, more than a room of 2 records (4 intervals) or the default room's 2048.
    """
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.timed.intervals import resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 20, 20), 1.0)
    samples = [(0.1 * k, (2.5 + (8.0 if k % 2 else 0.0), 2.5)) for k in range(1200)]
    pacer = Track.from_samples("pacer", 0.5, samples)
    for room in (2, None):
        found = safe_intervals(MoverPack.of([pacer], 0.5), grid, 0.0, 0.0, room=room)
        start = 3 * 22 + 3  # cell (2, 2), padded
        for _ in range(4):  # start and goal, twice: as planner.timed.search resolves them
            found.status[start] = 0
            resolve(start, 2, 2, found.arrays())
            assert found.count <= len(found.lower)
        assert (
            found.records[int(found.counts[0]) - 1, 1] - found.records[int(found.counts[0]) - 1, 0]
            >= 500
        )


def test_a_plan_from_a_cell_with_many_safe_intervals():
    """The endpoint's intervals outnumber the pool's first room; the search arrays grow to them.

    The pacer is on the start at departure, so the answer is the typed error naming it (with
    the old room checks the search wrote past its arrays instead).
    """
    city = build_map([], bounds=(0, 0, 20, 20), resolution=1.0)
    samples = [(0.1 * k, (2.5 + (8.0 if k % 2 else 0.0), 2.5)) for k in range(1200)]
    pacer = Track.from_samples("pacer", 0.5, samples)
    with pytest.raises(NoSafePlanError) as raised:
        plan(city, (2.5, 2.5), (17.5, 17.5), moving_obstacles=[pacer])
    assert raised.value.obstacle_id == "pacer"
