"""The warm-up's child processes: lanes, reports, a failing child, a cancel that kills them."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

import pytest

from planner import Deadline, PlanningCancelledError
from planner.warmup.groups import GROUPS, Group
from planner.warmup.workers import compile_in_processes, lanes


def _child(script: str) -> object:
    """A command running ``script`` with the lane's names in ``names`` and the report fd."""

    def command(names: Sequence[str], report_fd: int) -> list[str]:
        return [sys.executable, "-c", script, str(report_fd), *names]

    return command


_REPORTS = (  # reports each group done, as the real child does
    "import os, sys\n"
    "for name in sys.argv[2:]:\n"
    "    os.write(int(sys.argv[1]), f'{name} 0.5 0.25\\n'.encode())\n"
)
_REPORTS_ITS_PID_AND_WAITS = (  # its pid as a group's name, then waits for stdin to end
    "import os, sys\n"
    "os.write(int(sys.argv[1]), f'{os.getpid()} 0 0\\n'.encode())\n"
    "while os.read(0, 4096):\n"
    "    pass\n"
)


def test_each_group_goes_to_the_least_loaded_lane_costliest_first():
    weights = [
        Group(name, name, cost, lambda deadline: None)
        for name, cost in (("a", 5.0), ("b", 3.0), ("c", 3.0), ("d", 1.0))
    ]
    assert [[g.name for g in lane] for lane in lanes(weights, 2)] == [["a", "d"], ["b", "c"]]
    assert [[g.name for g in lane] for lane in lanes(weights, 9)] == [["a"], ["b"], ["c"], ["d"]]
    assert sorted(g.name for lane in lanes(GROUPS, 2) for g in lane) == sorted(
        g.name for g in GROUPS
    )


def test_every_group_a_child_reports_is_told_with_its_times():
    told = []
    compile_in_processes(
        [["a", "b"], ["c"]], Deadline.never(), lambda *report: told.append(report), _child(_REPORTS)
    )
    assert sorted(told) == [("a", 0.5, 0.25), ("b", 0.5, 0.25), ("c", 0.5, 0.25)]


def test_a_child_that_fails_or_stops_short_is_an_error():
    with pytest.raises(ChildProcessError, match="exited with 3 after 0 of its 1 groups"):
        compile_in_processes(
            [["a"]], Deadline.never(), lambda *_: None, _child("raise SystemExit(3)")
        )
    with pytest.raises(ChildProcessError, match="exited with 0 after 0 of its 2 groups"):
        compile_in_processes([["a", "b"]], Deadline.never(), lambda *_: None, _child("pass"))


def test_a_cancelled_deadline_kills_every_child():
    deadline, pids = Deadline.never(), []

    def told(pid: str, wall_s: float, cpu_s: float) -> None:
        pids.append(int(pid))
        if len(pids) == 2:  # both children run and wait: cancel now
            deadline.cancel()

    with pytest.raises(PlanningCancelledError):
        compile_in_processes([["a"], ["b"]], deadline, told, _child(_REPORTS_ITS_PID_AND_WAITS))
    for pid in pids:  # killed and reaped
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
