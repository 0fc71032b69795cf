"""The problem+json body of an error: its row's code, status and title, the error's own data.

The row comes from the one table (:func:`service.problems.table.kind_for`); what the body
adds is the error's detail, the request field it names (prefixed where the request holds
many, ``pairs[3]``) and the data it carries (an obstacle, an intent, a suggestion, ...).
Anything the table has no row for is ``internal_error`` with a fixed detail.

>>> from planner import PlanningCancelledError
>>> body = problem_for(PlanningCancelledError("search"), field_prefix="pairs[3]")
>>> body.code, body.status, body.field, body.detail
('cancelled', 503, 'pairs[3]', 'planning was cancelled (during search)')
>>> problem_for(KeyError("secret")).detail
'The service failed to handle this request; the failure has been logged.'
"""

from __future__ import annotations

from service.problems.errors import ServiceError
from service.problems.table import TYPE_PREFIX, kind_for, kind_named
from service.schemas.problems import Problem

__all__ = ["internal_problem", "problem_for"]


def _prefixed(prefix: str, field: str | None) -> str | None:
    if field is None:
        return prefix or None
    return f"{prefix}.{field}" if prefix else field


def problem_for(
    error: Exception, *, field_prefix: str = "", instance: str | None = None
) -> Problem:
    """The problem of a planner or service error; fields are prefixed (``pairs[3]``) if given.

    Anything without a row is ``internal_error`` with a fixed detail: never the exception's text.
    """
    kind = kind_for(error)
    if kind is kind_named("internal_error"):
        return internal_problem(instance)
    which = getattr(error, "which", "point")
    code = kind.code.format(which=which)
    field = error.field if isinstance(error, ServiceError) else kind.field
    return Problem(
        type=TYPE_PREFIX + code,
        title=kind.title,
        status=kind.status,
        detail=str(error),
        code=code,
        field=_prefixed(field_prefix, field.format(which=which) if field else None),
        instance=instance,
        obstacle_id=getattr(error, "obstacle_id", None),
        intent_id=getattr(error, "intent_id", None),
        time_s=getattr(error, "time_s", None),
        conflict_at=getattr(error, "conflict_at", None),
        current_version=getattr(error, "current_version", None),
        suggestion=getattr(error, "suggestion", None),
        suggestion_reason=getattr(error, "suggestion_reason", None),
        suggestion_url=getattr(error, "suggestion_url", None),
    )


def internal_problem(instance: str | None = None) -> Problem:
    """The 500 problem: a fixed detail, the failure itself is only logged."""
    return Problem(
        type=TYPE_PREFIX + "internal_error",
        title="Internal error",
        status=500,
        detail="The service failed to handle this request; the failure has been logged.",
        code="internal_error",
        instance=instance,
    )
