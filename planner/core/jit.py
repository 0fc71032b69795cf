"""The numba options of every kernel: four named sets, one for each kind of compiled function.

Every ``numba.njit`` in the planner takes one of these (``@numba.njit(**KERNEL)``), so what
a kernel is compiled with is said once, by the set's name:

* :data:`KERNEL`: a kernel called from Python (or from other kernels) that releases the GIL and
  is cached on disk; Python's error model, so a division by zero raises
  :class:`ZeroDivisionError` as it would in Python.
* :data:`IEEE_KERNEL`: the same, with numpy's error model: a division follows IEEE 754 (``x / 0``
  is ``inf`` or ``nan``) and numba adds no check to it. For kernels whose divisions are guarded
  by the code or meant to give ``inf``.
* :data:`HOT_KERNEL`: :data:`IEEE_KERNEL` without reference counting, for kernels called per
  edge, per segment or per search chunk that allocate nothing: every array argument of a call
  that is not inlined costs two atomic operations under reference counting, which measured
  several times the arithmetic of such a call. (A kernel that allocates cannot compile so.)
* :data:`INLINE`: a helper inlined into each caller in numba's IR, before typing. It is
  compiled as part of its caller and so with the caller's options (error model, reference
  counting, GIL); called from Python (a doctest) it compiles alone with numba's defaults.

The sets are read-only mappings.

>>> dict(HOT_KERNEL) == {**IEEE_KERNEL, "_nrt": False}
True
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

__all__ = ["HOT_KERNEL", "IEEE_KERNEL", "INLINE", "KERNEL"]

KERNEL: Mapping[str, Any] = MappingProxyType({"nogil": True, "cache": True})
IEEE_KERNEL: Mapping[str, Any] = MappingProxyType({**KERNEL, "error_model": "numpy"})
HOT_KERNEL: Mapping[str, Any] = MappingProxyType({**IEEE_KERNEL, "_nrt": False})
INLINE: Mapping[str, Any] = MappingProxyType({"inline": "always"})
