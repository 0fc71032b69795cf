"""GET /livez and GET /readyz answers."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

__all__ = ["Health", "Readiness"]


class Health(BaseModel):
    """Liveness."""

    status: Literal["alive"] = Field(description="Always 'alive'.")


class Readiness(BaseModel):
    """Readiness: the kernels are compiled and the demo map is registered."""

    status: Literal["ready"] = Field(description="Always 'ready' (else a 503 problem).")
    warm_up_ms: float = Field(description="Time the warm-up took, milliseconds.")
