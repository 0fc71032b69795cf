"""Whether a stored intent may meet a candidate, read from its document's bytes, not decoded.

An accept checks the neighbours whose extent overlaps the candidate's, and most of a new
flight's neighbours meet none of its volumes even by their boxes. Decoding such a neighbour
(its volumes, shapes and positions made and checked) only to learn that was most of a check's
time in a process that had not read it before (BENCHMARKS.md section 16). The sieve reads only
the volumes' boxes, windows and bands and sifts them as :func:`service.utm.first_conflict`
does, so it keeps every neighbour that could meet the candidate. It is conservative: it reads
the nominal and the off-nominal volumes whatever the state, and a document it cannot read
this way (version 1, malformed) may meet: it is decoded, and skipped there if unreadable.

>>> from service.utm import Volume, spans_of
>>> square = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
>>> mine = spans_of([Volume(square, None, 0.0, 50.0, 0.0, 60.0)])
>>> stored = b'{"document_version": 2, "volumes": [{"outline": [[10.004, 0], [20, 0], [20, 9]],'
>>> stored += b' "lower_m": 0, "upper_m": 50, "start_s": 30, "end_s": 90}]}'
>>> may_meet(stored, mine), may_meet(stored.replace(b"10.004", b"10.02"), mine)
(True, False)
>>> may_meet(b'{"document_version": 1, "points_m": [[0, 0]]}', mine)  # not read: decode it
True
>>> volume_limits(stored)
array([[10.004,  0.   , 20.   ,  9.   , 30.   , 90.   ,  0.   , 50.   ]])
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
import orjson

from service.utm import Spans, spans_meet, spans_of_limits

__all__ = ["VolumeLimits", "limits_meet", "may_meet", "volume_limits"]

_UNREAD = (orjson.JSONDecodeError, KeyError, TypeError, ValueError, IndexError, AttributeError)
_NOT_READ = np.zeros((0, 8))  # the reading of a document the sieve cannot read

VolumeLimits = npt.NDArray[np.float64]
"""Rows of (min_x, min_y, max_x, max_y, start, end, lower, upper); none: not read."""


def may_meet(document: bytes, spans: Spans) -> bool:
    """Whether the document's volumes may meet volumes of these spans (True: decode it)."""
    return limits_meet(volume_limits(document), spans)


def volume_limits(document: bytes) -> VolumeLimits:
    """The limits of every volume of the document (no rows where it cannot be read so)."""
    try:
        limits = _limits(orjson.loads(document))
    except _UNREAD:
        return _NOT_READ
    return _NOT_READ if limits is None else limits


def limits_meet(limits: VolumeLimits, spans: Spans) -> bool:
    """Whether volumes of these limits may meet volumes of these spans (True if none read)."""
    return not len(limits) or spans_meet(spans, spans_of_limits(limits))


def _limits(document: Any) -> npt.NDArray[np.float64] | None:
    """Rows of (min_x, min_y, max_x, max_y, start, end, lower, upper), or None: not read.

    In plain Python: a volume has a dozen vertices, too few for numpy to pay its way.
    """
    if not isinstance(document, dict) or document.get("document_version") != 2:
        return None
    items = [*document["volumes"], *document.get("off_nominal_volumes", [])]
    if not items:
        return None
    limits = np.array([(*_box(item), *_ends(item)) for item in items], dtype=float)
    return limits if np.isfinite(limits).all() else None


def _box(item: dict[str, Any]) -> tuple[float, float, float, float]:
    """A volume's box: its circle's, or its outline's (a vertex not [x, y] raises)."""
    if "circle" in item:
        x, y, r = item["circle"]
        return x - r, y - r, x + r, y + r
    xs, ys = zip(*item["outline"], strict=True)
    return min(xs), min(ys), max(xs), max(ys)


def _ends(item: dict[str, Any]) -> tuple[float, float, float, float]:
    return item["start_s"], item["end_s"], item["lower_m"], item["upper_m"]
