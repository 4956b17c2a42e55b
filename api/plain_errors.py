"""Validation errors in plain words: the field a user wrote and what is wrong with it, never pydantic's internals.

Pydantic names a union's members in an error's location (`constrained-str`, `function-before[_strict_json(), …]`,
`literal['rtabmap','gmapping']`) and reports every member's complaint; a user sent one value and wants to hear
about the field and what it takes. So each error's location keeps only the fields, a union's complaints are
narrowed to the member the value was meant for (text for a name, a mapping for an inline object), and pydantic's
phrases are reworded.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Any

from ga.space import PRESETS

WORLD_FIELD = "runner.simulator.world"
NAME_RULE = "1–64 letters, digits, '_' or '-'"
PHRASES: list[tuple[str, str]] = [
    (r"\bField required\b", "required"),
    (r"\bExtra inputs are not permitted\b", "not a field here (misspelt, or in the wrong place?)"),
    (r"^Input should be a valid dictionary( or object to extract fields from)?$", "should be a mapping of fields"),
    (r"^Input should be a valid boolean.*$", "should be true or false"),
    (r"^Input should be a valid integer.*$", "should be a whole number"),
    (r"^Input should be a valid number.*$", "should be a number"),
    (r"^Input should be a valid string$", "should be text"),
    (r"^Input should be a valid list$", "should be a list"),
    (r"^Input should be a finite number$", "should be a finite number"),
    (r"^Input should be greater than or equal to (.+)$", r"should be at least \1"),
    (r"^Input should be less than or equal to (.+)$", r"should be at most \1"),
    (r"^Input should be greater than (.+)$", r"should be more than \1"),
    (r"^Input should be less than (.+)$", r"should be less than \1"),
    (r"^String should match pattern '\^\[A-Za-z0-9_\\-\]\{1,64\}\$'$", f"should be a name of {NAME_RULE}"),
    (r"^String should have at most (\d+) characters?$", r"should have at most \1 characters"),
    (r"^String should have at least (\d+) characters?$", r"should have at least \1 characters"),
    (r"^List should have at least (\d+) items? after validation, not \d+$", r"should have at least \1 items"),
    (r"^List should have at most (\d+) items? after validation, not \d+$", r"should have at most \1 items"),
    (r"^Input should be ", "should be "),
]
LOCATED = re.compile(r"^[\w./\[\]-]+: ")
"""A part of a joined message that starts with a field's location (`objects.0.at: …`)."""
TAG = re.compile(r"[\[\(]|^[a-z]+(-[a-z]+)+$")
"""A location part that names a union member or a validator (pydantic's), not a field."""


def plain(errors: Iterable[dict[str, Any]]) -> list[dict[str, str]]:
    """[{field, message}] for pydantic's errors: one per field and complaint, in the order pydantic found them."""
    kept = _narrowed(list(errors))
    out: list[dict[str, str]] = []
    for error in kept:
        field = _field(error["loc"])
        item = {"field": field, "message": _message(field, error)}
        if item not in out:
            out.append(item)
    return out


def _field(loc: Iterable[Any]) -> str:
    parts = [str(p) for p in loc if p not in ("body", "query", "path") and not TAG.search(str(p))]
    return ".".join(parts) or "body"


def _narrowed(errors: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Of a union's complaints about one value, those of the member it was meant for: text was meant as a name
    (or a keyword such as a space's 'rtabmap'), a mapping as an inline object."""
    out = []
    for error in errors:
        loc = [str(p) for p in error["loc"]]
        at = next((i for i, p in enumerate(loc) if TAG.search(p)), None)
        if at is None:
            out.append(error)
            continue
        # pydantic reports the innermost input: an error below the member (an inline world's missing field) was
        # about a mapping, whatever its own input
        below = [p for p in loc[at + 1 :] if not TAG.search(p)]
        meant_as_text = not below and isinstance(error.get("input"), str)
        if meant_as_text == loc[at].startswith(("constrained-str", "str", "literal[")):
            out.append(error)
    return out


def _message(field: str, error: dict[str, Any]) -> str:
    value = error.get("input")
    if field == WORLD_FIELD and isinstance(value, str):
        if "/" in value or "." in value or "\\" in value:
            return (
                "a world is a name or an inline world, never a path: name a world the workers have (e.g. "
                "roboticslab), or send the file's content with `mogaslam submit --world-file FILE`"
            )
        return f"a world's name has {NAME_RULE} (or give an inline world as a mapping)"
    if field == "space" and isinstance(value, str):
        return f"a space is {', '.join(repr(name) for name in PRESETS)} or a mapping with genes"
    return reworded(str(error["msg"]))


def reworded(message: str) -> str:
    """Pydantic's phrases in plain words, inside a joined message too (an inline world's `a: …; b: …`)."""
    message = re.sub(r"^(Value error|Assertion failed), ", "", message)
    parts = []
    for part in message.split("; "):
        where, _, what = part.rpartition(": ") if LOCATED.match(part) else ("", "", part)
        for pattern, replacement in PHRASES:
            what = re.sub(pattern, replacement, what)
        parts.append(f"{where}: {what}" if where else what)
    return "; ".join(parts)
