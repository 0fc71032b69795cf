"""The suggestion lane: one suggestion at a time, and a bounded share of time when crowded.

The oracle is the arithmetic of the rest (a run of d seconds that turned a refusal away is
followed by d * (1 / share - 1) seconds without one), on an injected clock.
"""

from __future__ import annotations

import asyncio
import os
import threading

import pytest

from service.app.suggestion_lane import NICER, SuggestionLane


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_lane_nobody_crowds_never_rests():
    clock = _Clock()
    lane = SuggestionLane(0.25, clock=clock)
    for _ in range(5):  # one refusal after another, each planned for 2 s
        assert lane.enter()
        clock.now += 2.0
        lane.leave()


def test_a_crowded_lane_rests_so_suggestions_take_their_share():
    clock = _Clock()
    lane = SuggestionLane(0.25, clock=clock)
    planned = 0.0
    started = clock.now
    while clock.now < started + 100.0:  # a refusal every 0.1 s for 100 s, each plan 0.5 s long
        if lane.enter():
            end = clock.now + 0.5
            while clock.now < end - 1e-9:
                clock.now += 0.1
                assert not lane.enter()  # the lane is taken: answered at once
            lane.leave()
            planned += 0.5
        else:
            clock.now += 0.1
    assert planned / 100.0 == pytest.approx(0.25, abs=0.02)


def test_leave_without_enter_and_a_share_out_of_range_are_errors():
    with pytest.raises(RuntimeError):
        SuggestionLane(0.5).leave()
    for share in (0.0, 1.5):
        with pytest.raises(ValueError):
            SuggestionLane(share)


def test_a_suggestion_is_planned_on_the_lanes_own_nicer_thread():
    lane = SuggestionLane(0.25)
    caller = threading.get_native_id()
    assert lane.enter()

    async def planned() -> int:
        return await lane.submit(threading.get_native_id)

    thread = asyncio.run(planned())
    assert thread != caller
    assert lane.enter()  # the run left the lane when it ended
    nice = os.getpriority(os.PRIO_PROCESS, thread)  # the lane's thread is still there
    assert nice == min(19, os.getpriority(os.PRIO_PROCESS, caller) + NICER)
