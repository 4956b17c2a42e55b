"""422s in plain words: the field a user wrote and what it takes, never pydantic's internals (union members,
validator names, "Input should be …")."""

from __future__ import annotations

import pytest
from conftest import post

from api.plain_errors import plain, reworded

INTERNALS = ("function-", "constrained-str", "literal[", "Value error", "Input should", "dictionary or object",
             "Extra inputs", "Field required")  # fmt: skip

BAD_SPECS = [
    ({"runner": {"name": "simulator", "simulator": {"world": "/home/me/office.yaml"}}}, "runner.simulator.world",
     "a world is a name or an inline world, never a path"),
    ({"runner": {"name": "simulator", "simulator": {"world": "office.yaml"}}}, "runner.simulator.world",
     "never a path"),
    ({"runner": {"name": "simulator", "simulator": {"world": "my office"}}}, "runner.simulator.world",
     "a world's name has 1–64 letters, digits"),
    ({"runner": {"name": "simulator", "simulator": {"world": {"size_m": [4, 4]}}}}, "runner.simulator.world",
     "name: required"),
    ({"space": {"Vis/MinInliers": {"low": 1}}}, "space.genes", "required"),
    ({"space": "rtabmapp"}, "space",
     "a space is 'rtabmap', 'rtabmap-loop', 'rtabmap-lidar', 'gmapping' or a mapping with genes"),
    ({"space": "rtabmap-loop"}, "body", "the simulator runner's mimic does not model "
     "RGBD/ProximityPathMaxNeighbors, Vis/MaxDepth, Optimizer/Robust, Grid/RangeMax (it models"),
    ({"strategy": "annealing"}, "strategy", "should be 'ga', 'random', 'tpe' or 'gp'"),
    ({"strategy": "random", "crossover_rate": 0.5}, "body", "strategy random does not breed"),
    ({"strategy": "tpe", "crossover_rate": 0.5}, "body", "strategy tpe does not breed"),
    ({"population": 1}, "population", "should be at least 2"),
    ({"racing": {"min_runs": 1}}, "racing.min_runs", "should be at least 2"),
    ({"racing": {"min_runs": 6, "max_runs": 3}}, "racing", "racing needs min_runs ≤ max_runs"),
    ({"racing": {}, "setup": 2}, "body", "racing re-runs every member on each generation's seeds: setup 3 only"),
    ({"racing": {}, "repeats": 3}, "body", "give racing or repeats, not both"),
    ({"racing": {}, "paired": False}, "body", "it needs paired true"),
    ({"aggregate": {"how": "worst"}}, "body", "aggregate worst combines several runs of a member"),
    ({"aggregate": {"how": "cvar", "cvar_level": 0}}, "aggregate.cvar_level", "should be more than 0"),
    ({"aggregate": {"how": "max"}}, "aggregate.how", "should be 'mean', 'median', 'worst' or 'cvar'"),
    ({"paired": "maybe"}, "paired", "should be true or false"),
    ({"paired": 0}, "paired", "should be true or false"),  # never coerced, as numbers are not
    ({"setup": 7}, "setup", "should be 1, 2 or 3"),
    ({"runner": "simulator"}, "runner", "should be a mapping of fields"),
    ({"surprise": 1}, "surprise", "not a field here"),
    ({"constraints": [{"measure": "ate"}]}, "constraints.0", "a constraint on ate needs a min or a max"),
]  # fmt: skip


@pytest.mark.parametrize(("change", "field", "says"), BAD_SPECS)
def test_a_bad_spec_gets_one_plain_error_per_field(spec_checking_api, change, field, says):
    response = post(f"{spec_checking_api}/studies", json={"name": "plain", **change})
    assert response.status_code == 422
    problem = response.json()
    fields = [e["field"] for e in problem["errors"]]
    assert field in fields and len(fields) == len(set(fields)), problem
    assert says in next(e["message"] for e in problem["errors"] if e["field"] == field)
    text = str(problem)
    assert not [word for word in INTERNALS if word in text], text


def test_a_union_reports_only_the_member_the_value_was_meant_for():
    errors = [
        {"loc": ("body", "space", "literal['rtabmap','gmapping']"), "msg": "Input should be 'rtabmap'", "input": {}},
        {"loc": ("body", "space", "function-after[_unique_names(), ParameterSpace]", "genes"), "msg": "Field required",
         "input": {}},
    ]  # fmt: skip
    assert plain(errors) == [{"field": "space.genes", "message": "required"}]


def test_a_joined_message_is_reworded_part_by_part():
    said = reworded("Value error, name: Field required; objects.0.at: Input should be a valid list; x: Input should "
                    "be greater than or equal to 0")  # fmt: skip
    assert said == "name: required; objects.0.at: should be a list; x: should be at least 0"
