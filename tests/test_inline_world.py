"""A study that carries its own world: validated and bounded at the API, run by a worker that has no file of it."""

from __future__ import annotations

import copy
from importlib import resources

import httpx
import pytest
import yaml
from conftest import finish, post
from test_service import spec, submit

from slam_runner import simulate
from slam_runner.world.model import load_world
from worker.inline_world import EXAMPLE, MAX_INLINE_FEATURES, InlineWorld, materialise, world_key

SMALL_ROOM = EXAMPLE  # a 4 × 3 m room with one cupboard


def inline(world: dict, **overrides) -> dict:
    return spec(runner={"name": "simulator", "simulator": {"world": world, "odometry": "kobuki"}}, **overrides)


def with_change(path: str, value) -> dict:
    """SMALL_ROOM with one value replaced (path: dotted keys and list indices)."""
    world = copy.deepcopy(SMALL_ROOM)
    *parents, last = path.split(".")
    node = world
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return world


def test_the_schemas_example_world_is_a_valid_one():
    assert InlineWorld.model_json_schema()["examples"] == [EXAMPLE]
    assert InlineWorld.model_validate(EXAMPLE).name == "my-lab"


def test_the_derived_office_travels_inline_and_loads_as_its_file_does(tmp_path):
    text = resources.files("slam_runner.world.builtin").joinpath("tb3_office.yaml").read_text()
    data = {k: v for k, v in yaml.safe_load(text).items() if k != "source_map"}
    world = InlineWorld.model_validate(data)
    path = materialise(world, tmp_path)
    assert path.name == f"inline-{world_key(world)}.yaml" and materialise(world, tmp_path) == path
    loaded, original = load_world(path), load_world("tb3_office")
    assert loaded.spec.wall_lines == original.spec.wall_lines and loaded.parts == original.parts


def test_a_study_runs_on_an_inline_world_no_worker_has_a_file_of(processes, tmp_path):
    _, url = processes.api()
    processes.workers(1, url)
    study = submit(url, inline(SMALL_ROOM, population=3, generations=2))
    assert finish(url, study)["status"] == "finished"
    record = httpx.get(f"{url}/studies/{study}/generations/1").json()
    assert record["failed"] == 0
    member = record["members"][0]
    # the same room from a file gives the same map: the worker really ran this world, not a default one
    path = materialise(InlineWorld.model_validate(SMALL_ROOM), tmp_path)
    alone = simulate(member["params"], world=str(path), mode="deterministic", odometry="kobuki", seed=member["seed"])
    assert alone.objectives == member["objectives"]
    evaluation = httpx.get(f"{url}/studies/{study}/candidates/{member['candidate']}").json()["evaluations"][-1]
    assert evaluation["metrics"]["coverage_m2"] < 13  # about the 4 × 3 m room, not RoboticsLab's 36 m²


@pytest.mark.parametrize(
    ("world", "field", "says"),
    [
        (with_change("start.1", "1.5"), "runner.simulator.world", "start.1: should be a number"),
        (with_change("start.0", True), "runner.simulator.world", "start.0: should be a number"),
        (with_change("objects.0.texture", "marble"), "runner.simulator.world", "marble"),
        (with_change("start", [9.0, 1.0, 0.0]), "runner.simulator.world", "outside the interior"),
        # objects far away, huge, flat or spun: each would have cost a worker gigabytes or a NaN
        (with_change("objects.0.at", [1000.0, 1000.0]), "runner.simulator.world", "objects.0.at (1000, 1000) lies"),
        (with_change("objects.0.at", [1e300, 0.0]), "runner.simulator.world", "outside the walls' extent"),
        (with_change("objects.0.size_m", [1e6, 0.4]), "runner.simulator.world", "size_m.0: should be at most 20"),
        (with_change("objects.0.size_m", [0.0, 0.4]), "runner.simulator.world", "size_m.0: should be more than 0"),
        (with_change("objects.0.size_m", [0.6, -1.0]), "runner.simulator.world", "size_m.1: should be more than 0"),
        (with_change("objects.0.yaw_deg", 1e300), "runner.simulator.world", "yaw_deg: should be at most 3600"),
        ({**SMALL_ROOM, "source_map": "/etc/passwd.yaml"}, "runner.simulator.world", "source_map"),
        ({**SMALL_ROOM, "shell": "rm -rf /"}, "runner.simulator.world", "shell"),
        (
            {**with_change("textures.brick.features_per_m2", 2000.0), "interior_m": [20.0, 20.0]},
            "runner.simulator.world",
            "visual features",
        ),
        (with_change("textures.brick", {"features_per_m2": 10.0, "tile_m": 0.0001}), "runner.simulator.world", "tiles"),
        (
            {**SMALL_ROOM, "objects": [SMALL_ROOM["objects"][0]] * 1001},
            "runner.simulator.world",
            "at most 1000 items",
        ),
        (
            {**SMALL_ROOM, "textures": {f"t{i}": {"features_per_m2": 1.0} for i in range(33)} | SMALL_ROOM["textures"]},
            "runner.simulator.world",
            "at most 32 items",
        ),
    ],
)
def test_a_bad_inline_world_is_a_422_naming_the_field(spec_checking_api, world, field, says):
    response = post(f"{spec_checking_api}/studies", json=inline(world))
    assert response.status_code == 422, response.text
    errors = response.json()["errors"]
    assert any(e["field"].startswith(field) and says in e["message"] for e in errors), errors
    assert "Traceback" not in response.text


def test_nan_in_an_inline_world_is_refused(spec_checking_api):
    world = '{"name": "w", "interior_m": [4, 3], "start": [1, NaN, 0], "textures": {"brick": {"features_per_m2": 1}}}'
    body = '{"name": "t", "runner": {"simulator": {"world": ' + world + "}}}"
    response = post(f"{spec_checking_api}/studies", content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text
    assert "runner.simulator.world" in response.text


def test_the_feature_bound_leaves_room_for_a_building():
    office = load_world("tb3_office")
    from worker.inline_world import surface_load

    assert surface_load(office)[0] * 4 < MAX_INLINE_FEATURES


def test_submit_sends_a_world_file_inline(processes, tmp_path, monkeypatch, capsys):
    from conftest import API_TOKEN

    from mogaslam.cli import main

    _, url = processes.api()
    monkeypatch.setenv("MOGASLAM_TOKEN", API_TOKEN)
    (tmp_path / "study.yaml").write_text(yaml.safe_dump(spec(population=2, generations=1)))
    (tmp_path / "lab.yaml").write_text(yaml.safe_dump({**SMALL_ROOM, "source_map": "lab_map.yaml"}))
    argv = ["submit", str(tmp_path / "study.yaml"), "--world-file", str(tmp_path / "lab.yaml"), "--api", url]
    assert main(argv) == 0
    study = capsys.readouterr().out.split("submitted study ")[1].split()[0]
    sent = httpx.get(f"{url}/studies/{study}").json()["spec"]["runner"]["simulator"]["world"]
    assert InlineWorld.model_validate(sent) == InlineWorld.model_validate(SMALL_ROOM)  # source_map stayed here
    assert main([*argv[:3], str(tmp_path / "missing.yaml"), *argv[4:]]) == 2
    err = capsys.readouterr().err
    assert "missing.yaml" in err and "Traceback" not in err
