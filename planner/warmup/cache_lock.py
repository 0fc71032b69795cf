"""Serialise numba's cache writes across processes: a lock on the cache folder round each save.

Numba writes every cache file atomically (a temporary file, then renamed), so a reader never
sees half a file. But saving a kernel reads that kernel's index, adds the new signature and
writes the index back, unlocked: two processes that save two signatures of one kernel at once
can each write an index without the other's entry (a kernel compiled again later), or both
number their code file 1 and leave one signature's entry naming the other's code (a kernel
that runs with the wrong argument layout). Different kernels never share an index, and two
saves of one signature write the same entry, so only that case needs the lock; the warm-up's
processes share the map's and the search's kernels, some of them with two signatures.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from numba.core import caching

__all__ = ["serialise_cache_writes"]


def serialise_cache_writes() -> bool:
    """Make every numba cache save of this process hold an exclusive lock on its cache folder.

    ``flock`` on the folder, so the lock needs no file of its own and goes with the process.
    Idempotent; on a platform without ``fcntl`` nothing changes and it returns False.

    >>> serialise_cache_writes() and serialise_cache_writes()
    True
    """
    if sys.platform == "win32":
        return False
    import fcntl

    save = caching.IndexDataCacheFile.save
    if getattr(save, "serialised", False):
        return True

    def locked_save(self: Any, key: Any, data: Any) -> None:
        folder = os.open(self._cache_path, os.O_RDONLY)
        try:
            fcntl.flock(folder, fcntl.LOCK_EX)
            save(self, key, data)
        finally:
            os.close(folder)  # releases the lock

    locked_save.serialised = True  # type: ignore[attr-defined]
    caching.IndexDataCacheFile.save = locked_save  # type: ignore[method-assign]
    return True
