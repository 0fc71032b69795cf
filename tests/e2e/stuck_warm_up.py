"""An app whose warm-up never ends, for the end-to-end test of a stop during the warm-up.

``uvicorn --app-dir tests/e2e --factory stuck_warm_up:create_app``: its warm-up reports the
first of three steps, then has two child processes compile that never finish (each writes its
pid to a file in ``$STUCK_PIDS_DIR`` first), and once its deadline is cancelled sleeps on in its
thread, as a kernel compiling in the server process would: nothing can interrupt it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from fastapi import FastAPI

from planner import Deadline, WarmUpProgress
from planner.warmup.workers import compile_in_processes
from service.app.settings import Settings
from service.main import create_app as create_service

__all__ = ["create_app"]

_CHILD = (  # its pid to a file, then it waits for its standard input to end (never, alone)
    "import os, pathlib\n"
    "pathlib.Path(os.environ['STUCK_PIDS_DIR'], str(os.getpid())).touch()\n"
    "while os.read(0, 4096):\n"
    "    pass\n"
)


def _stuck_child(names: Sequence[str], report_fd: int) -> list[str]:
    import sys

    return [sys.executable, "-c", _CHILD]


def _stuck_warm_up(
    *, processes: int, progress: Callable[[WarmUpProgress], None], deadline: Deadline
) -> float:
    progress(WarmUpProgress(0, 3))
    progress(WarmUpProgress(1, 3, "static", "compiled the search (stuck next)", 1.0, 1.0))
    try:
        compile_in_processes([["taut"], ["timed"]], deadline, lambda *_: None, _stuck_child)
    finally:
        time.sleep(3600)
    return 0.0


def create_app() -> FastAPI:
    """The service with the stuck warm-up."""
    return create_service(Settings(demo_map=False), warm_up=_stuck_warm_up)
