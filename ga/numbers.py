"""JSON numbers as a schema means them: an integer field takes 3 or 3.0 but never `true` or "3"; a number field
takes 3 or 0.5 but never `true` or "0.5". Pydantic's lax mode would coerce both (bool is an int in Python), so a
request the schema calls invalid would be accepted."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BeforeValidator, Field


def _json_number(value: Any) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"expected a number, got {type(value).__name__}")
    return value


JsonInt = Annotated[int, BeforeValidator(_json_number)]
"""An integer (an integral float like 3.0 is one too; 3.5 is not)."""
JsonFloat = Annotated[float, BeforeValidator(_json_number)]


def json_int(**constraints: Any) -> Any:
    """JsonInt with its bounds inside (for `json_int(ge=0) | None`: bounds outside a union would not reach the
    JSON schema)."""
    return Annotated[int, Field(**constraints), BeforeValidator(_json_number)]


def json_float(**constraints: Any) -> Any:
    return Annotated[float, Field(**constraints), BeforeValidator(_json_number)]
