import numpy as np

from planner import APFConfig, PlanStatus, build_map
from planner.static.apf import Descent, apf_descend


def _wall_map():
    wall = [(9, 2), (11, 2), (11, 18), (9, 18)]
    return build_map([wall], bounds=(0, 0, 20, 20), resolution=0.5)


def test_stops_in_the_local_minimum_in_front_of_a_wall():
    run = apf_descend(_wall_map(), (5.0, 10.0), (15.0, 10.0), Descent(APFConfig(), 1.1))
    assert run.status is PlanStatus.LOCAL_MINIMUM
    assert run.iterations < APFConfig().max_iterations
    assert run.points[:, 0].max() < 9.0  # never passed through the wall


def test_reaches_a_target_in_open_space_and_ends_on_it():
    run = apf_descend(_wall_map(), (5.0, 1.0), (5.0, 19.0), Descent(APFConfig(), 1.1))
    assert run.status is PlanStatus.REACHED
    assert run.points[-1].tolist() == [5.0, 19.0]
    steps = np.hypot(*np.diff(run.points, axis=0).T)
    assert steps.max() <= APFConfig().step_m + 1e-9


def test_keeps_the_required_clearance_while_passing_an_obstacle():
    city = build_map([[(9, 9), (11, 9), (11, 11), (9, 11)]], bounds=(0, 0, 20, 20), resolution=0.5)
    run = apf_descend(city, (2.0, 12.5), (18.0, 12.5), Descent(APFConfig(), 1.1))
    assert run.status is PlanStatus.REACHED
    assert city.world.polyline_clearance(run.points) >= 1.1


def test_iteration_bound_is_a_status_not_a_hang():
    run = apf_descend(
        _wall_map(), (5.0, 1.0), (5.0, 19.0), Descent(APFConfig(), 1.1, max_iterations=10)
    )
    assert run.status is PlanStatus.ITERATION_LIMIT
    assert len(run.points) == 11


def test_oscillation_in_front_of_a_slot_is_detected_as_such():
    # the target lies beyond a 2 m slot, off its axis: the UAV bounces back and forth
    walls = [[(9, 0), (11, 0), (11, 9), (9, 9)], [(9, 11), (11, 11), (11, 20), (9, 20)]]
    city = build_map(walls, bounds=(0, 0, 20, 20), resolution=0.5)
    run = apf_descend(city, (4.0, 5.0), (16.0, 15.0), Descent(APFConfig(), 1.1))
    assert run.status is PlanStatus.OSCILLATION
    window = run.points[-(APFConfig().oscillation_window + 1) :]
    travelled = np.hypot(*np.diff(window, axis=0).T).sum()
    assert travelled > 5 * np.hypot(*(window[-1] - window[0]))  # moving, getting nowhere
    assert run.points[:, 0].max() < 9.0
