"""The geometric primitives of every kernel: closest approach, point-segment distance, crossing.

All are numba helpers inlined into their callers (:data:`planner.core.jit.INLINE`) on plain
floats, points as ``(x, y)`` pairs of arguments, but :func:`closer_than`, a kernel of its own:
inlined in numba's IR at its six call sites in the taut pass, with the eight helpers it inlines
in turn, it made the taut kernels take 39 s of CPU to compile instead of 19 s (a cold warm-up's
80 s instead of 60 s). Called, it gives the same paths to the bit; the taut pass takes 4-6 %
longer (0.03 ms of a median Hamburg plan's 1.7 ms).

The one formula under the distances is :func:`closest_offset`: the point of a linear motion
``r + s v`` (``s`` in ``[0, span]``) nearest the origin, ``s* = clamp(-r.v / v.v, 0, span)`` (0
where ``v`` is zero). A point ``p`` and a segment ``a-b`` are the motion ``r = a - p``,
``v = b - a`` over ``[0, 1]``; a mover and the UAV, both flying straight, are their relative
motion over the time they share.

>>> point_segment_distance(3.0, 4.0, 0.0, 0.0, 6.0, 0.0)
4.0
>>> point_segment_sq(9.0, 4.0, 0.0, 0.0, 6.0, 0.0), segment_parameter(9.0, 4.0, 0.0, 0.0, 6.0, 0.0)
(25.0, 1.0)
>>> closest_approach(-4.0, 3.0, 2.0, 0.0, 10.0)  # from (-4, 3) at (2, 0) per second, 10 s
(3.0, 2.0)
>>> crosses(0.0, 0.0, 2.0, 2.0, 0.0, 2.0, 2.0, 0.0), crosses(0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0, 0.0)
(True, False)
>>> segments_distance(0.0, 0.0, 2.0, 0.0, 1.0, 3.0, 1.0, 1.0)
1.0
>>> closer_than(0.0, 0.0, 2.0, 0.0, 1.0, 3.0, 1.0, 1.0, 1.0)  # touching is not closer
False
>>> cell_index(2.5, 0.0, 1.0, 10), cell_index(-3.0, 0.0, 1.0, 10), cell_index(99.0, 0.0, 1.0, 10)
(2, 0, 9)
"""

from __future__ import annotations

import math

import numba

from planner.core.jit import IEEE_KERNEL, INLINE

__all__ = [
    "box_gap",
    "cell_index",
    "closer_than",
    "closest_approach",
    "closest_offset",
    "crosses",
    "orientation",
    "point_segment_distance",
    "point_segment_sq",
    "segment_parameter",
    "segments_distance",
    "segments_sq",
]


@numba.njit(**INLINE)
def closest_offset(rx, ry, vx, vy, span):
    """The point of ``r + s v`` nearest the origin for ``s`` in ``[0, span]``: ``(x, y, s)``."""
    vv = vx * vx + vy * vy
    s = 0.0
    if vv > 0.0:
        s = min(max(-(rx * vx + ry * vy) / vv, 0.0), span)
    return rx + s * vx, ry + s * vy, s


@numba.njit(**INLINE)
def closest_approach(rx, ry, vx, vy, span):
    """The smallest ``|r + s v|`` for ``s`` in ``[0, span]``, and that ``s``."""
    x, y, s = closest_offset(rx, ry, vx, vy, span)
    return math.hypot(x, y), s


@numba.njit(**INLINE)
def segment_parameter(px, py, ax, ay, bx, by):
    """The fraction along segment a-b of its point nearest ``p`` (0 for a point segment)."""
    return closest_offset(ax - px, ay - py, bx - ax, by - ay, 1.0)[2]


@numba.njit(**INLINE)
def point_segment_sq(px, py, ax, ay, bx, by):
    """Squared distance from point ``p`` to segment a-b."""
    x, y, _ = closest_offset(ax - px, ay - py, bx - ax, by - ay, 1.0)
    return x * x + y * y


@numba.njit(**INLINE)
def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance from point ``p`` to segment a-b."""
    x, y, _ = closest_offset(ax - px, ay - py, bx - ax, by - ay, 1.0)
    return math.hypot(x, y)


@numba.njit(**INLINE)
def orientation(ax, ay, bx, by, px, py):
    """Twice the signed area of triangle a-b-p: > 0 where ``p`` is left of a->b, 0 on its line."""
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@numba.njit(**INLINE)
def crosses(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether segments a-b and c-d properly cross (touching is found by the distances)."""
    d1 = orientation(ax, ay, bx, by, cx, cy)
    d2 = orientation(ax, ay, bx, by, dx, dy)
    d3 = orientation(cx, cy, dx, dy, ax, ay)
    d4 = orientation(cx, cy, dx, dy, bx, by)
    return d1 * d2 < 0 and d3 * d4 < 0


@numba.njit(**INLINE)
def segments_sq(ax, ay, bx, by, cx, cy, dx, dy):
    """Squared distance between segments a-b and c-d (0 where they cross)."""
    if crosses(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        point_segment_sq(ax, ay, cx, cy, dx, dy),
        point_segment_sq(bx, by, cx, cy, dx, dy),
        point_segment_sq(cx, cy, ax, ay, bx, by),
        point_segment_sq(dx, dy, ax, ay, bx, by),
    )


@numba.njit(**INLINE)
def segments_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments a-b and c-d (0 where they cross)."""
    return math.sqrt(segments_sq(ax, ay, bx, by, cx, cy, dx, dy))


@numba.njit(**INLINE)
def box_gap(ax, ay, bx, by, cx, cy, dx, dy):
    """How far apart the boxes of segments a-b and c-d are along the axis they are furthest on.

    A lower bound on the segments' distance (negative where the boxes overlap on both axes).
    """
    return max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx),
               min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy))  # fmt: skip


@numba.njit(**IEEE_KERNEL)  # not inlined: see the module's docstring
def closer_than(ax, ay, bx, by, cx, cy, dx, dy, limit):
    """Whether segment a-b comes closer than ``limit`` to segment c-d (touching or crossing it).

    Two segments whose boxes are ``limit`` apart (:func:`box_gap`) are not measured.
    """
    if box_gap(ax, ay, bx, by, cx, cy, dx, dy) >= limit:
        return False
    if crosses(ax, ay, bx, by, cx, cy, dx, dy):
        return True
    return segments_sq(ax, ay, bx, by, cx, cy, dx, dy) < limit * limit


@numba.njit(**INLINE)
def cell_index(value, low, size, count):
    """The cell of ``count`` cells of ``size`` from ``low`` that holds a coordinate, clamped."""
    return min(max(int(math.floor((value - low) / size)), 0), count - 1)
