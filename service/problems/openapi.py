"""The OpenAPI side of the problem table: each route's error responses, the Problem schema's codes.

Both are made from :func:`service.problems.table.documented_kinds`, so the document lists exactly
the codes the service answers with.
"""

from __future__ import annotations

from typing import Any

from service.problems.table import PROBLEM_MEDIA_TYPE, documented_kinds
from service.schemas.problems import Problem

__all__ = ["document_problems", "problem_responses"]


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries for problem answers, listing each status's codes.

    >>> problem_responses(404)[404]["description"]  # doctest: +NORMALIZE_WHITESPACE
    'Problem (application/problem+json) with code: not_found, unknown_map, unknown_intent,
    unknown_suggestion.'
    """
    kinds = documented_kinds()
    entries: dict[int | str, dict[str, Any]] = {}
    for status in statuses:
        codes = [code for kind in kinds if kind.status == status for code in kind.codes()]
        entries[status] = {
            "description": f"Problem (application/problem+json) with code: {', '.join(codes)}."
        }
    return entries


def document_problems(openapi: dict[str, Any]) -> dict[str, Any]:
    """Declare every non-2xx response of an OpenAPI document as application/problem+json."""
    reference = {"$ref": "#/components/schemas/Problem"}
    for operations in openapi.get("paths", {}).values():
        for operation in operations.values():
            for status, response in operation.get("responses", {}).items():
                if not str(status).startswith("2"):
                    response["content"] = {PROBLEM_MEDIA_TYPE: {"schema": reference}}
    schemas = openapi.setdefault("components", {}).setdefault("schemas", {})
    if "Problem" not in schemas:
        schema = Problem.model_json_schema(ref_template="#/components/schemas/{model}")
        schemas.update(schema.pop("$defs", {}))
        schemas["Problem"] = schema
    codes = sorted({code for kind in documented_kinds() for code in kind.codes()})
    code_field = schemas["Problem"]["properties"]["code"]
    code_field["description"] = "Stable machine-readable code, one of: " + ", ".join(codes) + "."
    return openapi
