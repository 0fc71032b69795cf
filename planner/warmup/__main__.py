"""``python -m planner.warmup GROUP...``: compile these warm-up groups into numba's on-disk cache.

What each child of :func:`planner.warmup.workers.compile_in_processes` runs. With
``--report-fd FD`` every group done is written to that file descriptor as a line
``NAME SECONDS CPU_SECONDS``; with ``--exit-with-parent`` the process exits as soon as its
standard input closes (its parent is gone). Exits 0 once every group is compiled.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
from collections.abc import Sequence

from planner.core.deadline import Deadline
from planner.warmup.cache_lock import serialise_cache_writes
from planner.warmup.groups import GROUPS, compile_group, group_named

__all__ = ["main"]


def _exit_with_parent() -> None:
    """Exit, whatever is compiling, once standard input ends (the parent closed it or died)."""

    def watch() -> None:  # the raw descriptor: a buffered reader's lock would stall the exit
        while os.read(sys.stdin.fileno(), 4096):
            pass
        os._exit(1)

    threading.Thread(target=watch, name="warm-up parent watch", daemon=True).start()


def main(argv: Sequence[str] | None = None) -> int:
    """Compile the named groups in order, reporting each on ``--report-fd`` if given."""
    parser = argparse.ArgumentParser(prog="python -m planner.warmup", description=__doc__)
    parser.add_argument("groups", nargs="+", choices=[group.name for group in GROUPS])
    parser.add_argument("--report-fd", type=int, help="where to report each group done")
    parser.add_argument("--exit-with-parent", action="store_true", help="exit when stdin ends")
    args = parser.parse_args(argv)
    serialise_cache_writes()
    if args.exit_with_parent:
        _exit_with_parent()
    for name in args.groups:
        wall_s, cpu_s = compile_group(group_named(name), Deadline.never())
        if args.report_fd is not None:
            os.write(args.report_fd, f"{name} {wall_s:.3f} {cpu_s:.3f}\n".encode())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
