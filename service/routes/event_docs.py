"""A Server-Sent Events route's 200 answer in OpenAPI: one item schema per event name.

FastAPI documents an SSE answer as a generic event; :func:`document_events` replaces it with a
``oneOf`` of the route's events, each with its name, a numeric id and the JSON schema of its
data (OpenAPI 3.2's ``itemSchema``).
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

__all__ = ["document_events"]


def _variant(name: str, model: type[BaseModel]) -> dict[str, Any]:
    return {
        "type": "object",
        "title": f"{name} event",
        "required": ["event", "id", "data"],
        "properties": {
            "event": {"const": name},
            "id": {"type": "string", "pattern": "^[0-9]+$"},
            "data": {
                "type": "string",
                "contentMediaType": "application/json",
                "contentSchema": {"$ref": f"#/components/schemas/{model.__name__}"},
            },
        },
    }


def document_events(
    openapi: dict[str, Any], path: str, events: dict[str, type[BaseModel]], description: str
) -> dict[str, Any]:
    """Give the POST ``path``'s 200 answer the ``events`` (name -> data model) it streams."""
    operation = openapi.get("paths", {}).get(path, {}).get("post")
    if operation is None:
        return openapi
    schemas = openapi.setdefault("components", {}).setdefault("schemas", {})
    for model in events.values():
        schema = model.model_json_schema(ref_template="#/components/schemas/{model}")
        for key, value in schema.pop("$defs", {}).items():
            schemas.setdefault(key, value)
        schemas.setdefault(model.__name__, schema)
    variants = [_variant(name, model) for name, model in events.items()]
    content = operation["responses"]["200"].setdefault("content", {})
    content["text/event-stream"] = {"itemSchema": {"oneOf": variants}}
    operation["responses"]["200"]["description"] = description
    return openapi
