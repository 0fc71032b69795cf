"""Giving the memory a worker freed back to the system (glibc's ``malloc_trim``).

glibc keeps freed blocks in its arenas (one per planning thread) for the next allocation, and
raises its mmap threshold after each large array is freed, so the arrays of a city's windows
(a few MiB to a few tens of MiB each) end up in arenas that never shrink: after a round of city
plans a worker's RSS stood some hundreds of MiB above what its caches hold. A trim after a city
plan gives those pages back. Elsewhere (another libc) it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools

__all__ = ["give_back_freed_memory"]


@functools.cache
def _malloc_trim() -> ctypes._CFuncPtr | None:  # type: ignore[name-defined]
    name = ctypes.util.find_library("c")
    if name is None:
        return None
    trim = getattr(ctypes.CDLL(name), "malloc_trim", None)
    if trim is not None:
        trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int
    return trim


def give_back_freed_memory() -> bool:
    """Return the free pages of every arena to the system; whether the libc can (glibc)."""
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)
    return True
