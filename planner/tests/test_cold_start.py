"""The first plan of a process compiles the kernels before its own deadline starts."""

from types import SimpleNamespace

from planner import PlannerConfig, build_map, plan, planning, warmup
from planner.core import deadline as deadline_clock


def test_the_first_plan_compiles_before_its_default_deadline_starts(monkeypatch):
    now_s = [1000.0]  # the deadlines' clock: it moves only while the stand-in compiles
    monkeypatch.setattr(deadline_clock, "time", SimpleNamespace(monotonic=lambda: now_s[0]))
    compiled = []

    def slow_compile() -> float:  # stands for numba compiling: far longer than the deadline
        now_s[0] += 300.0
        planning._KERNELS_READY.set()
        compiled.append(True)
        return 300e3

    monkeypatch.setattr(planning, "_KERNELS_READY", type(planning._KERNELS_READY)())
    monkeypatch.setattr(warmup, "warm_up", slow_compile)
    square = build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 12, 12))
    first = plan(square, (1, 1), (11, 11), config=PlannerConfig(deadline_s=0.2))
    again = plan(square, (1, 1), (11, 11), config=PlannerConfig(deadline_s=0.2))
    assert compiled == [True]  # once per process
    assert first.status == again.status == "reached"
