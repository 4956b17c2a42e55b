"""Schemathesis hooks: the study spec's cross-field rules, which JSON Schema cannot state, taught to its generator.

The OpenAPI schema says each field's type and bounds; StudyCreate also checks rules that compare fields, and
answers 422 naming them (its schema description lists them). Without this hook schemathesis draws bodies that
break them and reports the 422 as "valid data rejected". The rules are written out here on their own — not by
calling the API's validator, which would make the check vacuous — so a spec the API refuses for any other reason
is still reported. Loaded by `schemathesis.toml`: run `schemathesis run URL/openapi.json --checks all` from the
repository's root.
"""

from __future__ import annotations

import math
from typing import Any

import schemathesis

from ga.space import PRESETS
from slam_runner import GMAPPING_PARAMETERS
from slam_runner import MIMIC_PARAMETERS as SIMULATOR_PARAMETERS
from slam_runner import RTABMAP_NAME_PATTERN as RTABMAP_NAME


def _gene_is_consistent(gene: dict[str, Any]) -> bool:
    """low ≤ default ≤ high, and an int gene's three numbers whole."""
    low, high, default = gene["low"], gene["high"], gene["default"]
    if not low <= default <= high:
        return False
    return gene.get("kind", "float") != "int" or all(v == math.floor(v) for v in (low, high, default))


def _names(space: str | dict[str, Any]) -> list[str]:
    return PRESETS[space].names if isinstance(space, str) else [g["name"] for g in space["genes"]]


PROXIES = {"n_c", "n_e", "eta", "eta_canvas", "coverage_m2"}
SOURCE_PAIR = {"source_error", "source_missed"}
WORLDS_WITHOUT_SOURCE_MAP = {"roboticslab", "qbot2_room", "office_partition"}


def _measures_are_measurable(body: dict[str, Any], runner: str) -> bool:
    """Truth measures need a simulated runner; the source pair a world other than the built-ins without a map;
    a constraint needs a bound, and min ≤ max."""
    constraints = body.get("constraints") or []
    for c in constraints:
        low, high = c.get("min"), c.get("max")
        if (low is None and high is None) or (low is not None and high is not None and low > high):
            return False
    names = {*body.get("objectives", ["n_c", "n_e", "eta"]), *(c["measure"] for c in constraints)}
    if names - PROXIES and runner not in ("simulator", "rtabmap_sim"):
        return False
    world = body.get("runner", {}).get("simulator", {}).get("world", "roboticslab")
    return not (names & SOURCE_PAIR and world in WORLDS_WITHOUT_SOURCE_MAP)


ROBOT_OF_RUNNER = {"simulator": "turtlebot2", "rtabmap_sim": "turtlebot2", "gmapping_sim": "turtlebot3"}
OTHER_ROBOTS_DRIFT = {"turtlebot2": "real", "turtlebot3": "kobuki"}


def _robot_is_consistent(runner: dict[str, Any]) -> bool:
    """A simulated runner maps with one robot: the platform, if given, is that robot, and the odometry is not the
    other robot's real drift."""
    robot = ROBOT_OF_RUNNER.get(runner.get("name", "simulator"))
    if robot is None:
        return True
    options = runner.get("simulator") or {}
    if options.get("platform") not in (None, robot):
        return False
    return options.get("odometry") != OTHER_ROBOTS_DRIFT[robot]


def spec_is_consistent(body: dict[str, Any]) -> bool:
    """Whether a schema-valid spec also keeps the rules between its fields."""
    space = body.get("space", "rtabmap")
    if isinstance(space, dict) and not all(_gene_is_consistent(g) for g in space["genes"]):
        return False
    if body.get("min_coverage_m2") is not None and body.get("min_coverage_fraction") is not None:
        return False  # one coverage bound at most
    if _inline_world(body):
        return False  # an inline world's own rules (textures defined, start inside, bounded features) are
        # many; tests/test_inline_world.py covers them, the fuzzer sends world names
    runner = body.get("runner", {}).get("name", "simulator")
    if not _measures_are_measurable(body, runner):
        return False
    if not _robot_is_consistent(body.get("runner") or {}):
        return False
    names = _names(space)
    if runner == "simulator" and not set(names) <= set(SIMULATOR_PARAMETERS):
        return False  # the built-in simulator knows RTAB-Map's parameters only
    if runner == "gmapping_sim" and (not set(names) <= set(GMAPPING_PARAMETERS) or body.get("setup", 3) == 1):
        return False  # GMapping's own parameters, and no setup 1 (it has no database to reprocess)
    return runner != "rtabmap_sim" or all(RTABMAP_NAME.match(n) for n in names)


@schemathesis.hook
def filter_case(context: schemathesis.HookContext, case: schemathesis.Case) -> bool:
    """Drop positive (schema-valid) POST /studies cases that break a cross-field rule, in every phase (the
    coverage phase applies filter_case, not filter_body). Negative cases are left alone: they must be refused."""
    meta = case.meta
    route = (case.method.upper(), case.path)
    if route not in {("POST", "/studies"), ("POST", "/studies/{study}/validate")}:
        return True
    positive = meta is None or meta.generation.mode.is_positive  # the examples phase sends schema-valid bodies only
    if not positive or not isinstance(case.body, dict):
        return True
    try:
        if route == ("POST", "/studies/{study}/validate"):
            return not _inline_world(case.body) and _robot_is_consistent(case.body.get("runner") or {})
        return spec_is_consistent(case.body)
    except (KeyError, TypeError, AttributeError, ValueError):  # not the schema's shape after all: let it be judged
        return True


def _inline_world(body: dict[str, Any]) -> bool:
    return isinstance((body.get("runner") or {}).get("simulator", {}).get("world"), dict)
