"""Compile warm-up groups in child processes that fill numba's on-disk cache; stop them at once.

Each child is ``python -m planner.warmup GROUP...`` (:mod:`planner.warmup.__main__`), a fresh
interpreter importing the same ``planner`` as this process, in a session of its own (a
terminal's Ctrl-C reaches the server, which stops them). It reports each group it finishes as
a line ``NAME SECONDS CPU_SECONDS`` on a pipe, and exits when its standard input closes, so a child
never outlives its parent by more than the kernel it is compiling. The parent polls every
:data:`_POLL_S`: a cancelled deadline kills every child within that.
"""

from __future__ import annotations

import os
import selectors
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from planner.core.deadline import Deadline
from planner.warmup.groups import Group

__all__ = ["Command", "child_command", "compile_in_processes", "lanes"]

_POLL_S = 0.05
_PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])  # the folder holding this planner

Command = Callable[[Sequence[str], int], list[str]]


def child_command(names: Sequence[str], report_fd: int) -> list[str]:
    """The command of a child that compiles the groups ``names``, reporting on ``report_fd``."""
    child = [sys.executable, "-m", "planner.warmup", "--exit-with-parent"]
    return [*child, "--report-fd", str(report_fd), *names]


def lanes(groups: Sequence[Group], processes: int) -> list[list[Group]]:
    """The groups shared among at most ``processes`` children, each lane in the groups' order.

    A lane is one child's groups, run one after the other (a later group loads what an
    earlier one compiled). The costliest group goes first to the least loaded lane, by the
    groups' :attr:`~Group.cost_s`, so that the lanes end about together.

    >>> from planner.warmup.groups import GROUPS
    >>> [[group.name for group in lane] for lane in lanes(GROUPS, 2)]
    [['static', 'apf'], ['taut', 'timed']]
    >>> [[group.name for group in lane] for lane in lanes(GROUPS, 1)]
    [['static', 'taut', 'apf', 'timed']]
    """
    shares: list[list[Group]] = [[] for _ in range(max(1, min(processes, len(groups))))]
    for group in sorted(groups, key=lambda g: -g.cost_s):
        min(shares, key=lambda lane: sum(g.cost_s for g in lane)).append(group)
    order = {group.name: i for i, group in enumerate(groups)}
    ordered = [sorted(lane, key=lambda g: order[g.name]) for lane in shares]
    return sorted(ordered, key=lambda lane: order[lane[0].name])


@dataclass(eq=False)
class _Child:
    """One running child: its groups, its process, its report pipe and what it said so far."""

    names: tuple[str, ...]
    process: subprocess.Popen[bytes]
    reports: int
    said: bytes = b""
    finished: list[str] = field(default_factory=list)
    ended: bool = False  # its pipe is closed: it said all it will

    @classmethod
    def start(cls, names: Sequence[str], command: Command) -> _Child:
        read_fd, write_fd = os.pipe()
        path = os.pathsep.join(filter(None, [_PACKAGE_ROOT, os.environ.get("PYTHONPATH")]))
        try:
            process = subprocess.Popen(
                command(names, write_fd),
                pass_fds=(write_fd,),
                stdin=subprocess.PIPE,
                env={**os.environ, "PYTHONPATH": path},
                start_new_session=True,
            )
        except BaseException:
            os.close(read_fd)
            raise
        finally:
            os.close(write_fd)
        return cls(tuple(names), process, read_fd)

    def read(self) -> list[tuple[str, float, float]]:
        """The groups it reported since the last read: (name, seconds, CPU seconds)."""
        chunk = os.read(self.reports, 4096)
        self.ended = not chunk
        *lines, self.said = (self.said + chunk).split(b"\n")
        fields = [line.split() for line in lines]
        done = [(name.decode(), float(wall), float(cpu)) for name, wall, cpu in fields]
        self.finished += [name for name, _, _ in done]
        return done

    @property
    def over(self) -> bool:
        """Whether it exited and all it said is read."""
        return self.ended and self.process.poll() is not None

    def check(self) -> None:
        """Raise if it failed, or exited without reporting every group."""
        code = self.process.poll()
        if code or (self.over and self.finished != list(self.names)):
            raise ChildProcessError(
                f"the warm-up process for {', '.join(self.names)} exited with {code} "
                f"after {len(self.finished)} of its {len(self.names)} groups"
            )

    def stop(self) -> None:
        """Kill it if it still runs, and close its pipes."""
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        if self.process.stdin is not None:
            self.process.stdin.close()
        os.close(self.reports)


def compile_in_processes(
    lanes: Sequence[Sequence[str]],
    deadline: Deadline,
    on_group: Callable[[str, float, float], None],
    command: Command = child_command,
) -> None:
    """Run one child per lane (its groups' names) until all are done; ``on_group`` as each ends.

    ``on_group`` gets the group's name, seconds and CPU seconds.

    Raises :class:`ChildProcessError` when a child fails (its traceback is on this process's
    stderr) and the deadline's error once it is cancelled or past; the children are killed
    either way.
    """
    children: list[_Child] = []
    with selectors.DefaultSelector() as selector:
        try:
            for names in lanes:
                children.append(_Child.start(names, command))
                selector.register(children[-1].reports, selectors.EVENT_READ, children[-1])
            while not all(child.over for child in children):
                deadline.check("warm-up")
                for key, _ in selector.select(timeout=_POLL_S):
                    for name, wall_s, cpu_s in key.data.read():
                        on_group(name, wall_s, cpu_s)
                    if key.data.ended:
                        selector.unregister(key.fd)
                for child in children:
                    child.check()
        finally:
            for child in children:
                child.stop()
