"""The state file on disk: opened by one process at a time, a removed file's leftovers set aside.

SQLite names a database's write-ahead log and shared-memory index after the file's path
(``state.sqlite3-wal``, ``-shm``). A process that opens the path after the file was removed
creates a new database beside the removed one's log and index and would read their pages as its
own (and share them with the processes still on the removed file); so :func:`set_aside_leftovers`
moves them away first, while the opener holds the folder's opening lock (:func:`opening`).

:class:`FileIdentity` is the file a store opened (device and inode): :meth:`FileIdentity.check`
raises :class:`StoreUnavailableError` once the path names another file or none, which is how a
worker notices that it no longer shares one file with the others. One ``os.stat`` (a few
microseconds).

What cannot be caught here: a file renamed over the path while a process still has the old one
open finds the old one's ``-wal`` beside it, and SQLite reads it as the new file's own. The
processes on the old file refuse from then on, but the file put in place is only safe when
every worker was stopped first.
"""

from __future__ import annotations

import fcntl
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from service.store.base import StoreUnavailableError

__all__ = ["FileIdentity", "WriteTurns", "opening", "set_aside_leftovers"]

_TURN_POLL_S = 0.0005  # how often a writer waiting for its turn looks again


def _beside(path: Path, suffix: str) -> Path:
    return path.with_name(path.name + suffix)


@dataclass(frozen=True)
class FileIdentity:
    """The file that ``path`` named when the store opened it."""

    path: Path
    device: int
    inode: int

    @classmethod
    def of(cls, path: Path) -> FileIdentity:
        """The file ``path`` names now."""
        found = os.stat(path)
        return cls(path, found.st_dev, found.st_ino)

    def check(self) -> None:
        """Raise unless ``path`` still names this file."""
        try:
            found = os.stat(self.path)
        except FileNotFoundError:
            raise StoreUnavailableError(self._lost("removed")) from None
        except OSError as error:
            name = self.path.name
            raise StoreUnavailableError(
                f"the state file {name} cannot be checked ({error.strerror})"
            ) from error
        if (found.st_dev, found.st_ino) != (self.device, self.inode):
            raise StoreUnavailableError(self._lost("replaced"))

    def _lost(self, how: str) -> str:
        return (
            f"the state file {self.path.name} was {how} while this worker served from it: "
            "it no longer shares one store with the other workers, so it reads and writes "
            "nothing; restart every worker against one file"
        )


@contextmanager
def opening(path: Path) -> Iterator[None]:
    """Hold the folder's opening lock (``<file>.lock``): one process opens the file at a time."""
    with open(_beside(path, ".lock"), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


class WriteTurns:
    """The writers' turns on one file across processes (``<file>.write.lock``, an flock).

    SQLite's own wait for its write lock sleeps 1, 2, 5, 10 ... 100 ms between tries, so two
    workers writing at once lose tens of milliseconds a write to it; a writer that takes its
    turn here first finds SQLite's lock free. Waiting looks again every half millisecond, up to
    ``timeout_s`` (then SQLite's own wait takes over, and its timeout answers).
    """

    def __init__(self, path: Path, timeout_s: float) -> None:
        self._file = open(_beside(path, ".write.lock"), "a")  # noqa: SIM115 (held open)
        self._timeout_s = timeout_s

    @contextmanager
    def turn(self) -> Iterator[None]:
        """Hold the turn for the block (one thread of a process at a time: the caller's lock)."""
        give_up = time.monotonic() + self._timeout_s
        held = False
        while not held and time.monotonic() < give_up:
            try:
                fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
                held = True
            except BlockingIOError:
                time.sleep(_TURN_POLL_S)
        try:
            yield
        finally:
            if held:
                fcntl.flock(self._file, fcntl.LOCK_UN)

    def close(self) -> None:
        """Close the lock file (the turn is given back with it)."""
        self._file.close()


def set_aside_leftovers(path: Path) -> list[Path]:
    """Move away the log and index of a removed file; what was moved (nothing if it is there).

    The log is kept as ``<file>-wal.orphaned`` (its pages belong to no file any more); the
    index, which holds nothing of its own, is removed. The leftovers are looked for before the
    file: SQLite makes the file before its log, so a file made meanwhile is never missed.
    """
    wal, shm = _beside(path, "-wal"), _beside(path, "-shm")
    if not (wal.exists() or shm.exists()) or path.exists():
        return []
    moved = []
    if wal.exists():
        os.replace(wal, _beside(wal, ".orphaned"))
        moved.append(wal)
    if shm.exists():
        shm.unlink()
        moved.append(shm)
    return moved
