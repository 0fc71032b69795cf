"""Where a cold warm-up's time goes: each warm-up group's compile, then the costliest kernels.

``python -m bench.suites.cold_start --steps`` runs this in a process with a fresh numba cache.
"""

from __future__ import annotations

import time
from collections import Counter

from bench.common.markdown import num, table

__all__ = ["compile_steps"]


def compile_steps() -> None:
    """In a process with a fresh cache: each group's compile time, then the costliest kernels."""
    from numba.core import event

    own: Counter[str] = Counter()
    stack: list[list[float]] = []

    class Kernels(event.Listener):  # exclusive compile time of each kernel
        def on_start(self, data: event.Event) -> None:
            stack.append([time.perf_counter(), 0.0])

        def on_end(self, data: event.Event) -> None:
            began, nested = stack.pop()
            spent = time.perf_counter() - began
            function = data.data["dispatcher"].py_func
            own[f"{function.__module__}.{function.__qualname__}"] += spent - nested
            if stack:
                stack[-1][1] += spent

    event.register("numba:compile", Kernels())
    from planner import Deadline
    from planner.warmup.groups import GROUPS, compile_group

    rows = []
    for group in GROUPS:
        wall_s, cpu_s = compile_group(group, Deadline.never())
        rows.append([group.name, group.holds, num(wall_s, 1), num(cpu_s, 1)])
    print("\n".join(table(["group", "holds", "s", "CPU s"], rows)))
    print()
    top = [[name, num(seconds, 2)] for name, seconds in own.most_common(12)]
    print("\n".join(table(["kernel (with what numba inlines into it)", "own compile s"], top)))
