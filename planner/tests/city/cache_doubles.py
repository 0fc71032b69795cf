"""What the window-cache tests share: a deadline that says when it was checked, a small map."""

from __future__ import annotations

import threading

from planner import Deadline, PlanningMap, build_map


class WatchedDeadline(Deadline):
    """No time limit; ``checked`` is set once a waiting thread checks it."""

    def __init__(self) -> None:
        super().__init__()
        self.checked = threading.Event()

    def check(self, stage: str) -> None:
        self.checked.set()
        super().check(stage)


def small_map() -> PlanningMap:
    """A 40 m square map with one 10 m block."""
    return build_map([[(10, 10), (20, 10), (20, 20), (10, 20)]], bounds=(0, 0, 40, 40))
