import numpy as np
import pytest

from planner import PlannerConfig, Track, UAVConfig, build_map
from planner.core.config import TimeAwareConfig
from planner.core.deadline import Deadline
from planner.core.errors import InvalidTrackError, PlanningCancelledError
from planner.moving.separation import closest_approach
from planner.problem.problem import PlanningProblem
from planner.replan.events import DoneEvent, PlanEvent, ProgressEvent, ReplanEvent, SimulationConfig
from planner.replan.loop import simulate
from planner.replan.session import ReplanSession

WALLS = [[(0, 0), (60, 0), (60, 2), (0, 2)], [(0, 12), (60, 12), (60, 14), (0, 14)]]


@pytest.fixture(scope="module")
def street():
    return build_map(WALLS, bounds=(0, 0, 60, 14), resolution=0.5)


def _turner():
    # heads away along y, then at t = 4 turns into the street towards the UAV's line
    return Track.from_samples(
        "turner", 0.5, [(-5.0, (30.0, 12.0)), (4.0, (30.0, 12.0 - 0.1)), (6.0, (26.0, 7.0))]
    )


def _run(city, tracks, observe, **kw):
    problem = PlanningProblem(city, (2.0, 7.0), (58.0, 7.0))
    return list(simulate(problem, tracks, SimulationConfig(observe=observe, **kw)))


def _check_flight(done: DoneEvent, tracks):
    assert np.all(np.diff(done.path.times_s) >= 0)
    for track in tracks:
        distance, _ = closest_approach(done.path, track)
        found = next(s for s in done.metrics.separations if s.obstacle_id == track.id)
        assert found.distance_m == pytest.approx(distance)


def test_events_are_typed_and_ordered(street):
    head_on = Track.constant_velocity("h", 0.5, -5.0, (78.0, 7.0), (-2.0, 0.0))
    events = _run(street, [head_on], "full", progress_every=5)
    assert isinstance(events[0], PlanEvent)
    assert isinstance(events[-1], DoneEvent)
    assert all(isinstance(e, ProgressEvent) for e in events[1:-1])
    done = events[-1]
    assert done.status == "reached"
    assert done.metrics.collisions == 0 and done.metrics.separation_losses == 0
    assert done.path.points[-1].tolist() == [58.0, 7.0]
    _check_flight(done, [head_on])


def test_history_is_surprised_by_a_turn_and_replans(street):
    events = _run(street, [_turner()], "history")
    replans = [e for e in events if isinstance(e, ReplanEvent)]
    assert replans, "the turn must force a replan"
    reason = replans[0].reason
    assert reason.obstacle_id == "turner"
    assert reason.method in ("apf_detour", "replan")
    assert reason.predicted_distance_m < 1.1 + 0.5
    done = events[-1]
    assert done.status == "reached"
    assert done.metrics.collisions == 0
    assert done.metrics.replans == len(replans)
    _check_flight(done, [_turner()])


def test_full_knowledge_needs_no_replan(street):
    events = _run(street, [_turner()], "full")
    assert not any(isinstance(e, ReplanEvent) for e in events)
    assert events[-1].metrics.separation_losses == 0


def test_deterministic(street):
    first = _run(street, [_turner()], "history")
    second = _run(street, [_turner()], "history")
    assert len(first) == len(second)
    assert first[-1].path.times_s.tolist() == second[-1].path.times_s.tolist()
    assert first[-1].path.points.tolist() == second[-1].path.points.tolist()


def test_bounded_by_steps_and_deadline(street):
    events = _run(street, [], "full", max_steps=3)
    assert events[-1].status == "timeout" and events[-1].metrics.arrival_s is None
    deadline = Deadline.never()
    problem = PlanningProblem(street, (2.0, 7.0), (58.0, 7.0), deadline=deadline)
    loop = simulate(problem, [], SimulationConfig())
    next(loop)
    deadline.cancel()
    with pytest.raises(PlanningCancelledError):
        next(loop)


def test_no_safe_plan_when_the_goal_is_taken(street):
    parked = Track.from_samples("parked", 1.0, [(-1.0, (58.0, 7.0)), (0.0, (58.0, 7.0))])
    events = _run(street, [parked], "full", wait_for_plan_s=2.0, progress_every=0)
    assert len(events) == 1 and events[0].status == "no_safe_plan"
    assert events[0].path.end_s == 2.0  # it hovered at the start, trying again
    assert np.all(events[0].path.points == np.array([2.0, 7.0]))


def _slow(city, tracks, **kw):
    """A flight along the street (56 m) at 1 m/s: 56 s, beyond a time-aware horizon of 20 s."""
    config = PlannerConfig(time_aware=TimeAwareConfig(horizon_s=20.0))
    problem = PlanningProblem(city, (2.0, 7.0), (58.0, 7.0), UAVConfig(speed_mps=1.0), config)
    return list(simulate(problem, tracks, SimulationConfig(observe="full", **kw)))


def test_a_slow_flight_with_nothing_moving_is_not_bound_by_the_horizon(street):
    """Nothing to keep the separation from: it plans and arrives, as the static plan does."""
    events = _slow(street, [], progress_every=0)
    assert isinstance(events[0], PlanEvent) and events[-1].status == "reached"
    assert events[-1].metrics.arrival_s == pytest.approx(56.0, abs=1.0)


def test_a_goal_beyond_the_horizon_is_said_so_and_not_waited_for(street):
    """A mover far off blocks nothing: the horizon is the reason, and a wait cannot mend it."""
    far = Track.from_samples("far", 0.5, [(0.0, (59.0, 3.0)), (1.0, (59.0, 3.0))])
    events = _slow(street, [far], progress_every=0, wait_for_plan_s=10.0)
    done = events[-1]
    assert len(events) == 1 and done.status == "no_safe_plan"
    assert "horizon of 20 s" in done.detail and "far" not in done.detail
    assert len(done.metrics.step_ms) == 1  # one decision, no hovering retries
    assert done.path.end_s == 0.0


def test_session_replans_on_a_threatening_observation(street):
    session = ReplanSession(PlanningProblem(street, (2.0, 7.0), (58.0, 7.0)))
    assert session.observe("far", 0.5, 0.0, (59.0, 3.0)) is None
    assert session.observe("far", 0.5, 1.0, (59.0, 3.0)) is None  # it stays out of the way
    first = session.observe("bird", 0.3, 0.0, (40.0, 7.0))  # hovering on the route
    assert isinstance(first, ReplanEvent) and first.reason.obstacle_id == "bird"
    session.observe("bird", 0.3, 1.0, (38.0, 7.0))  # now seen coming head-on at 2 m/s
    bird = Track.from_samples("bird", 0.3, [(0.0, (40.0, 7.0)), (1.0, (38.0, 7.0))])
    distance, _ = closest_approach(session.plan.path, bird)
    assert distance >= 1.1 + 0.3 - 1e-6
    with pytest.raises(InvalidTrackError):
        session.observe("bird", 0.3, 0.5, (37.0, 7.0))
    on_plan = session.plan.path.position_at(1.0).tolist()
    assert session.update_uav(1.0, on_plan) is None
    pushed = session.update_uav(1.5, (on_plan[0], on_plan[1] + 2.0))  # blown off its plan
    assert isinstance(pushed, ReplanEvent) and pushed.reason.obstacle_id is None
    assert pushed.plan.waypoints[0].tolist() == [on_plan[0], on_plan[1] + 2.0]
    assert pushed.plan.times_s[0] == 1.5


@pytest.mark.parametrize("observe", ["history", "full"])
def test_quiet_steps_check_only_the_new_stretch_and_decide_the_same(street, monkeypatch, observe):
    import planner.replan.loop as replanning

    tracks = [
        _turner(),
        Track.constant_velocity("h", 0.5, -5.0, (90.0, 6.0), (-2.5, 0.0)),
        Track.from_samples("s", 0.5, [(-5.0, (40.0, 2.5)), (3.0, (40.0, 6.0)), (9.0, (40.0, 6.5))]),
    ]
    windows = []
    checked = replanning.find_conflict

    def spy(path, pack, now_s, horizon_s):
        windows.append(horizon_s)
        return checked(path, pack, now_s, horizon_s)

    monkeypatch.setattr(replanning, "find_conflict", spy)
    incremental = _run(street, tracks, observe)
    assert min(windows) < 1.0  # most steps checked only the stretch the horizon gained
    monkeypatch.setattr(replanning._Predictions, "keys", None)

    def always_new(self, tracks_, now_s, sim, required_m):
        seen = replanning._observed(tracks_, now_s, sim.observe, sim.prediction_margin_m)
        self.pack = replanning.MoverPack.of(seen, required_m)
        self.checked_until_s = -np.inf

    monkeypatch.setattr(replanning._Predictions, "observe", always_new)
    windows.clear()
    whole = _run(street, tracks, observe)
    assert min(windows) == 30.0  # the reference checks the whole horizon every step
    assert [type(e) for e in incremental] == [type(e) for e in whole]
    done, reference = incremental[-1], whole[-1]
    assert done.status == reference.status
    assert done.path.times_s.tolist() == reference.path.times_s.tolist()
    assert done.path.points.tolist() == reference.path.points.tolist()
    assert len(done.metrics.step_cpu_ms) == len(done.metrics.step_ms) == done.metrics.steps
