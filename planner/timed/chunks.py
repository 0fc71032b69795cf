"""How many expansions each time-aware kernel call gets: about 50 ms at the measured cost.

The search pauses between calls to check its deadline; how often it pauses changes when it
stops, never what it finds.
"""

from __future__ import annotations

__all__ = ["FIRST_CHUNK", "next_chunk"]

_CHUNK_EXPANSIONS = 100_000  # most expansions of one kernel call
FIRST_CHUNK = 256  # expansions of the first call of a search, which measures their cost
_LEAST_CHUNK = 16  # an expansion that resolves many movers' intervals can take 0.3 ms
_CHUNK_S = 0.05  # what one call should take: its expansions follow the measured cost


def next_chunk(expanded: int, took_s: float) -> int:
    """Expansions for the next kernel call: about :data:`_CHUNK_S` at the cost just measured.

    An expansion's cost depends on the movers near it (from well under a microsecond to a
    third of a millisecond where it resolves the safe intervals of many long tracks), so a
    fixed count would let one call outlast the deadline by seconds. The count changes only
    where the search pauses, never what it finds.

    >>> next_chunk(1_000, 0.01), next_chunk(1_000, 0.0), next_chunk(10, 1.0)
    (5000, 100000, 16)
    """
    if took_s <= 0:
        return _CHUNK_EXPANSIONS
    return max(_LEAST_CHUNK, min(_CHUNK_EXPANSIONS, int(expanded * _CHUNK_S / took_s)))
