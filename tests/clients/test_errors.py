"""The exception tree: one class per problem code, grouped, named after its code."""

from __future__ import annotations

from clients import errors as e
from clients.problem_lookup import error_for_problem, problem_class
from clients.results import Problem


def test_every_code_has_its_own_named_class_in_the_module():
    for code, cls in e.PROBLEM_CODES.items():
        assert getattr(e, cls.__name__) is cls, code
        assert cls.__name__ in e.__all__
        assert issubclass(cls, e.ProblemError) and cls.__mro__[1] is not e.ProblemError
        assert problem_class(code) is cls


def test_an_unknown_code_falls_back_to_its_status_group():
    error = error_for_problem(Problem(status=503, code="brand_new"))
    assert type(error) is e.ServiceUnavailableError and error.code == "brand_new"
    assert type(error_for_problem(Problem(status=418, code="teapot"))) is e.ProblemError


def test_transport_errors_are_apart_from_problems():
    assert not issubclass(e.TransportError, e.ProblemError)
    assert issubclass(e.ConnectError, e.TransportError)
    assert issubclass(e.RequestTimeoutError, e.TransportError)
    assert issubclass(e.ProblemError, e.SkyrouteError) and issubclass(
        e.TransportError, e.SkyrouteError
    )


def test_the_client_knows_exactly_the_codes_the_service_answers():
    from service.problems.table import documented_kinds

    service_codes = {code for kind in documented_kinds() for code in kind.codes()}
    missing, stale = service_codes - set(e.PROBLEM_CODES), set(e.PROBLEM_CODES) - service_codes
    assert not missing, f"add a line for {sorted(missing)} to the table in clients/errors.py"
    assert not stale, f"the service no longer answers {sorted(stale)}"
