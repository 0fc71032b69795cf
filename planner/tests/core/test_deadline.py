import pytest
import shapely

from planner import (
    Deadline,
    PlannerConfig,
    PlanningCancelledError,
    PlanningTimeoutError,
    build_map,
    plan,
)

BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]
STAGES = ("A* search", "APF descent", "shortcutting", "measuring")
# the APF detours run only with the cautious floors (margin_keep=0; with the exact ones they
# cannot raise the margin): that is where the descent's deadline check is seen
DETOURING = PlannerConfig(margin_keep=0.0)


class StopAt(Deadline):
    """A deadline that records each stage it is checked in and cancels itself at one."""

    def __init__(self, stage: str | None = None) -> None:
        super().__init__()
        self.stop_at = stage
        self.seen: list[str] = []

    def check(self, stage: str) -> None:
        self.seen.append(stage)
        if stage == self.stop_at:
            self.cancel()
        super().check(stage)


@pytest.fixture(scope="module")
def town():
    return build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)


def test_every_stage_of_the_hybrid_checks_the_one_deadline(town):
    recorder, detouring = StopAt(), StopAt()
    plan(town, (4.0, 4.0), (90.0, 92.0), deadline=recorder)
    plan(town, (4.0, 4.0), (90.0, 92.0), deadline=detouring, config=DETOURING)
    assert set(STAGES) - {"APF descent"} | {"tautening"} <= set(recorder.seen)
    assert "APF descent" not in recorder.seen
    assert set(STAGES) <= set(detouring.seen)


@pytest.mark.parametrize("stage", STAGES)
def test_a_cancel_stops_the_plan_in_each_stage(town, stage):
    with pytest.raises(PlanningCancelledError) as raised:
        plan(town, (4.0, 4.0), (90.0, 92.0), deadline=StopAt(stage), config=DETOURING)
    assert raised.value.stage == stage
    assert raised.value.code == "cancelled"


def test_an_expired_deadline_is_a_timeout_naming_the_stage(town):
    with pytest.raises(PlanningTimeoutError) as raised:
        plan(town, (4.0, 4.0), (90.0, 92.0), deadline=Deadline.after(0.0))
    assert raised.value.stage == "A* search"


def test_the_apf_baseline_checks_the_deadline_too(town):
    with pytest.raises(PlanningCancelledError) as raised:
        plan(town, (4.0, 4.0), (90.0, 92.0), algorithm="apf", deadline=StopAt("APF descent"))
    assert raised.value.stage == "APF descent"


def test_a_child_deadline_ends_with_its_parent_and_shares_its_cancel_flag():
    parent = Deadline.after(100.0)
    child = parent.within(0.0)
    assert child.expired and not parent.expired
    parent.cancel()
    assert child.cancelled
