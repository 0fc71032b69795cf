"""Compile every numba kernel before the first plan: in this process, or in child processes.

``warm_up()`` runs the groups' tiny plans (:mod:`planner.warmup.groups`) here, one after the
other, compiling each kernel or loading it from numba's on-disk cache. ``warm_up(processes=2)``
first tries to load them all here, and at the first kernel missing from the cache stops and has
that many children compile the groups into the cache (:mod:`planner.warmup.workers`: both cores
busy, a count of groups done, and children that a cancelled deadline kills at once), then loads
them here. ``progress`` hears of each step; the deadline's cancel flag stops the whole warm-up.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from numba.core import event

from planner.core.deadline import Deadline
from planner.warmup.cache_lock import serialise_cache_writes
from planner.warmup.groups import GROUPS, compile_group, group_named
from planner.warmup.workers import compile_in_processes, lanes

__all__ = ["WarmUpProgress", "warm_up"]


@dataclass(frozen=True)
class WarmUpProgress:
    """How far a warm-up is: ``done`` of ``total`` steps; the last step, what it did, its time.

    ``step_s`` is the step's time and ``cpu_s`` the CPU time of the process that ran it (much
    less than ``step_s``: the machine was busy). The first report (``done == 0``) only gives
    the total.
    """

    done: int
    total: int
    step: str = ""
    detail: str = ""
    step_s: float = 0.0
    cpu_s: float = 0.0


class _NotCachedError(Exception):
    """A kernel is missing from numba's cache (the probe stops at it, before compiling)."""


class _CompileWatch(event.Listener):
    """Counts the kernels compiled (not loaded) by one thread; stops the first one if asked."""

    def __init__(self, stop: bool) -> None:
        self.thread, self.stop, self.compiled = threading.get_ident(), stop, 0

    def on_start(self, data: Any) -> None:
        if threading.get_ident() == self.thread:
            if self.stop:
                raise _NotCachedError
            self.compiled += 1

    def on_end(self, data: Any) -> None:
        pass


@contextmanager
def _watching(stop: bool) -> Iterator[_CompileWatch]:
    watch = _CompileWatch(stop)
    event.register("numba:compile", watch)
    try:
        yield watch
    finally:
        event.unregister("numba:compile", watch)


class _Steps:
    """Counts the steps and tells ``progress`` of each."""

    def __init__(self, total: int, progress: Callable[[WarmUpProgress], None] | None) -> None:
        self.done, self.total, self.progress = 0, total, progress or (lambda _: None)
        self.progress(WarmUpProgress(0, total))

    def step(self, name: str, detail: str, times: tuple[float, float], last: bool = False) -> None:
        """One more step done (every step, if ``last``), and its (seconds, CPU seconds)."""
        self.done = self.total if last else self.done + 1
        self.progress(WarmUpProgress(self.done, self.total, name, detail, *times))


def _in_process(steps: _Steps, deadline: Deadline) -> None:
    for group in GROUPS:
        times = compile_group(group, deadline)
        steps.step(group.name, f"compiled or loaded {group.holds} here", times)


def _load_all(deadline: Deadline, stop_at_compile: bool) -> tuple[int | None, tuple[float, float]]:
    """Run every group here: how many kernels compiled meanwhile (None: one was not cached)."""
    started, cpu = time.perf_counter(), time.process_time()
    try:
        with _watching(stop_at_compile) as watch:
            for group in GROUPS:
                compile_group(group, deadline)
        compiled: int | None = watch.compiled
    except _NotCachedError:
        compiled = None
    return compiled, (time.perf_counter() - started, time.process_time() - cpu)


def _in_processes(steps: _Steps, processes: int, deadline: Deadline) -> None:
    compiled, times = _load_all(deadline, stop_at_compile=True)
    if compiled is not None:
        steps.step("load", "loaded every kernel here: numba's cache held them all", times, True)
        return

    def done(name: str, wall_s: float, cpu_s: float) -> None:
        detail = f"compiled {group_named(name).holds} in a child process"
        steps.step(name, detail, (wall_s, cpu_s))

    shares = [[group.name for group in lane] for lane in lanes(GROUPS, processes)]
    compile_in_processes(shares, deadline, done)
    compiled, times = _load_all(deadline, stop_at_compile=False)
    steps.step("load", f"loaded every kernel here ({compiled} not cached: compiled here)", times)


def warm_up(
    *,
    processes: int = 0,
    progress: Callable[[WarmUpProgress], None] | None = None,
    deadline: Deadline | None = None,
) -> float:
    """Compile every numba kernel (or load it from the cache) with tiny plans; returns ms.

    ``processes`` > 0 has that many children compile what the cache lacks (see the module;
    where ``fcntl`` is missing, as on Windows, it compiles here);
    ``progress`` is called at the start and after each step; ``deadline`` (default: none)
    bounds the whole warm-up and its cancel flag stops it, children included.

    >>> warm_up() >= 0
    True
    """
    started = time.perf_counter()
    deadline = deadline or Deadline.never()
    if serialise_cache_writes() and processes > 0:  # children need the lock
        _in_processes(_Steps(len(GROUPS) + 1, progress), processes, deadline)
    else:
        _in_process(_Steps(len(GROUPS), progress), deadline)
    return (time.perf_counter() - started) * 1e3
