"""The OpenAPI schema documents what a client sends: every field of a study or validation spec (nested ones
too) has a description, the spec has an example, and every route says what it does."""

from __future__ import annotations

import json

from api.app import create_app
from api.settings import Settings


def _schema() -> dict:
    return create_app(Settings(redis_url="redis://127.0.0.1:1/0", controller=False)).openapi()


def _fields(components: dict, name: str, seen: set[str]) -> list[tuple[str, str, dict]]:
    if name in seen:
        return []
    seen.add(name)
    found = []
    for field, schema in components[name].get("properties", {}).items():
        found.append((name, field, schema))
        for ref in json.dumps(schema).split('"$ref": "#/components/schemas/')[1:]:
            found += _fields(components, ref.split('"')[0], seen)
    return found


def test_every_spec_field_and_every_route_is_documented():
    schema = _schema()
    components = schema["components"]["schemas"]
    roots = ("StudyCreate", "ValidationCreate", "VerificationCreate")
    fields = [f for root in roots for f in _fields(components, root, set())]
    assert {m for m, _, _ in fields} >= {"StudyCreate", "RunnerChoice", "SimulatorOptions", "Gene", "ParameterSpace"}
    assert [f"{m}.{f}" for m, f, s in fields if not s.get("description")] == []
    assert {"crossover_rate", "time_cap_s", "recording_seed", "space"} <= {f for _, f, _ in fields}
    assert components["StudyCreate"]["examples"][0]["population"] == 50
    undocumented = [
        f"{m.upper()} {p}" for p, ops in schema["paths"].items() for m, op in ops.items() if not op.get("description")
    ]
    assert undocumented == []


def test_the_schema_says_the_coverage_bounds_are_one_or_the_other():
    from api.schemas import StudyCreate

    both = StudyCreate.model_json_schema()["not"]  # both given as numbers: invalid (null is absent)
    assert both["required"] == ["min_coverage_m2", "min_coverage_fraction"]
    assert all(both["properties"][name] == {"type": "number"} for name in both["required"])
