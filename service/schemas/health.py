"""GET /livez and GET /readyz answers."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

__all__ = ["Health", "Readiness", "StoreDown", "Warming"]


class Health(BaseModel):
    """Liveness."""

    status: Literal["alive"] = Field(description="Always 'alive'.")


class Readiness(BaseModel):
    """Readiness: the kernels are compiled and the demo map is registered."""

    status: Literal["ready"] = Field(
        description="Always 'ready' (else 503: Warming, StoreDown, or a problem)."
    )
    warm_up_ms: float = Field(description="Time the warm-up took, milliseconds.")


class Warming(BaseModel):
    """Not ready yet: the planner's kernels are warming up (the 503 answer of ``/readyz``)."""

    status: Literal["warming"] = Field(description="Always 'warming'.")
    done: int = Field(ge=0, description="Warm-up steps done.")
    total: int = Field(
        ge=0,
        description="Warm-up steps in all: the groups of kernels compiled (in child processes "
        "when numba's cache lacks them), loaded into the server, then the demo map; 0 until "
        "the warm-up has begun.",
    )
    detail: str = Field(description="What the service is doing, for a human.")


class StoreDown(BaseModel):
    """Not ready: the state store cannot be used (a 503 answer of ``/readyz``).

    The SQLite file is not a database, holds tables of another shape, or was removed or
    replaced while serving; or Redis does not answer. Planning on the demo map goes on; what
    needs the store (registering a map, map ids, intents) answers 503 ``store_unavailable``.
    """

    status: Literal["store_unavailable"] = Field(description="Always 'store_unavailable'.")
    detail: str = Field(description="Why the store cannot be used, for a human.")
