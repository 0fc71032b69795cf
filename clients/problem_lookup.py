"""Which client exception a problem answer raises: its code's class, else its status group's.

>>> from clients.errors import PointError
>>> error = error_for_problem(Problem.from_json({"status": 422, "code": "start_in_obstacle",
...     "title": "Point inside an obstacle", "detail": "start (50, 50) is inside 'b1'",
...     "field": "start", "obstacle_id": "b1"}))
>>> type(error).__name__, isinstance(error, PointError), error.code, error.problem.obstacle_id
('StartInObstacleError', True, 'start_in_obstacle', 'b1')
>>> str(error)
"start_in_obstacle (422): start (50, 50) is inside 'b1' [start]"
"""

from __future__ import annotations

from collections.abc import Mapping

from clients.errors import (
    PROBLEM_CODES,
    AuthError,
    InvalidRequestError,
    LimitError,
    ProblemError,
    ServiceUnavailableError,
    UnknownResourceError,
    UnplannableError,
)
from clients.results import Problem

__all__ = ["error_for_problem", "problem_class"]

_GROUP_BY_STATUS: Mapping[int, type[ProblemError]] = {
    400: InvalidRequestError,
    401: AuthError,
    404: UnknownResourceError,
    408: ServiceUnavailableError,
    413: LimitError,
    409: UnplannableError,
    415: InvalidRequestError,
    422: UnplannableError,
    429: ServiceUnavailableError,
    500: ServiceUnavailableError,
    503: ServiceUnavailableError,
    507: LimitError,
}


def problem_class(code: str) -> type[ProblemError]:
    """The class raised for a problem code (``KeyError`` if the table does not know it).

    >>> problem_class("unknown_map").__name__, problem_class("unknown_map").__mro__[1].__name__
    ('UnknownMapError', 'UnknownResourceError')
    """
    return PROBLEM_CODES[code]


def error_for_problem(problem: Problem) -> ProblemError:
    """The exception for a problem answer: its code's class, else its status group's."""
    cls = PROBLEM_CODES.get(problem.code)
    if cls is None:
        cls = _GROUP_BY_STATUS.get(problem.status, ProblemError)
    return cls(problem)
