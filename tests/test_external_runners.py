"""External runners for real: `mogaslam run` as the external program, fake RTAB-Map tools as scripts, hung
commands killed with their children."""

from __future__ import annotations

import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import mogaslam_run_template

from slam_runner import simulate
from slam_runner.backends.rtabmap.tools import reprocess_argv
from slam_runner.external.commands import (
    CommandRunnerConfig,
    LogEta,
    RtabmapRunnerConfig,
    eta_from_log,
    run_command,
    run_rtabmap,
)
from slam_runner.maps.files import encode_pgm, read_map, read_rtabmap_g2_pgm
from slam_runner.maps.metrics import MAP_OBJECTIVES
from slam_runner.process import RunFailed, render
from worker.runner_config import RunnerFileError, load_runner_file

PARAMS = {"Mem/RehearsalSimilarity": 0.3, "Kp/MaxDepth": 4.0, "Vis/MinInliers": 12}
VALUES = {"seed": 3, "study": "s", "generation": 0, "candidate": 1, "attempt": 0}
MOGASLAM_RUN = mogaslam_run_template("deterministic")


def test_templates_expand_parameters_and_refuse_anything_else():
    argv = render(
        ["prog", "{params}", "--seed={seed}", "{out}/x", "{param[Kp/MaxDepth]}"], {**VALUES, "out": "/o"}, PARAMS
    )
    assert argv == [
        "prog",
        "--Mem/RehearsalSimilarity",
        "0.3",
        "--Kp/MaxDepth",
        "4.0",
        "--Vis/MinInliers",
        "12",
        "--seed=3",
        "/o/x",
        "4.0",
    ]
    with pytest.raises(RunFailed, match="unknown placeholder"):
        render(["{nope}"], VALUES, PARAMS)
    with pytest.raises(RunFailed, match="attribute access"):
        render(["{seed.__class__}"], VALUES, PARAMS)


def test_command_runner_runs_a_real_program_and_measures_its_map():
    config = CommandRunnerConfig(kind="command", command=MOGASLAM_RUN, map="{out}/map.yaml", timeout_s=120)
    result = run_command(config, PARAMS, VALUES)
    direct = simulate(
        {"Vis/MinInliers": 12, "Kp/MaxDepth": 4.0}, world="roboticslab", mode="deterministic", odometry="kobuki", seed=3
    )
    assert result.objectives == {name: direct.objectives[name] for name in MAP_OBJECTIVES}  # η needs local maps
    assert result.metrics.coverage_m2 > 30


def test_command_failures_name_the_problem():
    fails = CommandRunnerConfig(
        kind="command", command=[sys.executable, "-c", "import sys; sys.stderr.write('boom'); sys.exit(3)"]
    )
    with pytest.raises(RunFailed, match="status 3; stderr: boom"):
        run_command(fails, PARAMS, VALUES)
    no_map = CommandRunnerConfig(kind="command", command=[sys.executable, "-c", "pass"])
    with pytest.raises(RunFailed, match="wrote no map"):
        run_command(no_map, PARAMS, VALUES)
    missing = CommandRunnerConfig(kind="command", command=["/no/such/program"])
    with pytest.raises(RunFailed, match="program not found"):
        run_command(missing, PARAMS, VALUES)


def test_a_hung_command_is_killed_at_its_timeout_with_all_its_children(tmp_path):
    pids = tmp_path / "pids"
    script = textwrap.dedent(f"""
        import subprocess, sys, time
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        open({str(pids)!r}, "w").write(str(child.pid))
        time.sleep(60)
    """)
    config = CommandRunnerConfig(kind="command", command=[sys.executable, "-c", script], timeout_s=1.5)
    started = time.monotonic()
    with pytest.raises(RunFailed, match=r"timed out after 1\.5 s"):
        run_command(config, PARAMS, VALUES)
    assert time.monotonic() - started < 10
    child = int(pids.read_text())
    time.sleep(0.2)
    assert not _alive(child)


def _alive(pid: int) -> bool:
    """Running, not gone and not a zombie awaiting its reaper."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def test_eta_is_averaged_over_local_maps_from_the_log(tmp_path):
    log = "grid: occupied=10 total=1000\nnoise\ngrid: occupied=30 total=1000\n"
    spec = LogEta(file="{out}/log", pattern=r"occupied=(?P<occupied>\d+) total=(?P<total>\d+)")
    assert eta_from_log(log, spec) == pytest.approx(0.02)
    with pytest.raises(RunFailed, match="no local-map statistics"):
        eta_from_log("nothing", spec)
    config = CommandRunnerConfig(
        kind="command",
        command=[*MOGASLAM_RUN[:-2], "--out", "{out}"],
        eta_from_log=LogEta(file="{out}/metrics.json", pattern=r'"eta": (?P<eta>[0-9.e-]+)'),
    )
    result = run_command(config, PARAMS, VALUES)
    assert result.log_eta is not None and result.objectives["eta"] == result.log_eta


def _g2_pgm(path: Path) -> np.ndarray:
    image = np.full((40, 50), 89, np.uint8)
    image[10:30, 10:40] = 178
    image[10, 10:40] = 0
    path.write_bytes(encode_pgm(image, 0.05))
    return image


def _script(path: Path, body: str) -> Path:
    path.write_text(f"#!{sys.executable}\n" + textwrap.dedent(body))
    path.chmod(0o755)
    return path


def test_rtabmap_reprocess_command_and_g2_map(tmp_path):
    database = tmp_path / "input.db"
    database.write_bytes(b"SQLite format 3\0")
    calls = tmp_path / "calls"
    fake = _script(
        tmp_path / "rtabmap-reprocess",
        f"""
        import sys, pathlib, numpy as np
        sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})
        from test_external_runners import _g2_pgm
        open({str(calls)!r}, "w").write(" ".join(sys.argv[1:]))
        output = pathlib.Path(sys.argv[-1])
        _g2_pgm(output.with_name(output.stem + "_map.pgm"))
    """,
    )
    config = RtabmapRunnerConfig(kind="rtabmap", database=database, reprocess=str(fake), timeout_s=30)
    assert reprocess_argv(config.reprocess, PARAMS, database, Path("/o/output.db")) == [
        str(fake),
        "-g2",
        "--Kp/MaxDepth",
        "4",
        "--Mem/RehearsalSimilarity",
        "0.3",
        "--Vis/MinInliers",
        "12",
        str(database),
        "/o/output.db",
    ]  # the same command, names sorted and values as RTAB-Map's text, as setup 1 with the installed tools runs it
    for hostile in ("-help", "--Vis/MinInliers", "Vis/MinInliers x"):
        with pytest.raises(ValueError, match=r"not an RTAB-Map parameter name \(Group/Name\)"):
            reprocess_argv(config.reprocess, {hostile: 1}, database, Path("/o/output.db"))
    result = run_rtabmap(config, PARAMS)
    assert calls.read_text().startswith("-g2 --Kp/MaxDepth 4 --Mem/RehearsalSimilarity 0.3")
    assert result.metrics.occupied_cells == 30 and result.metrics.free_cells == 19 * 30
    assert result.metrics.unknown_cells == 40 * 50 - 20 * 30
    assert not Path(calls.read_text().split()[-1]).parent.exists()  # the temporary databases are gone


def test_g2_values_are_read_as_classes_not_through_map_server_thresholds(tmp_path):
    path = tmp_path / "output_map.pgm"
    _g2_pgm(path)
    classes = read_rtabmap_g2_pgm(path, 0.05)
    thresholds = read_map(path)
    assert classes.occupied.sum() == 30
    assert thresholds.occupied.sum() > 30  # 89 reads as p = 0.651 > 0.65: unknown would count as occupied
    path.write_bytes(encode_pgm(np.full((4, 4), 200, np.uint8), 0.05))
    with pytest.raises(ValueError, match="not an rtabmap -g2 map"):
        read_rtabmap_g2_pgm(path, 0.05)


def test_rtabmap_export_path_and_failures(tmp_path):
    database = tmp_path / "input.db"
    database.write_bytes(b"x")
    reprocess = _script(tmp_path / "reprocess", "import sys, pathlib; pathlib.Path(sys.argv[-1]).write_bytes(b'db')")
    export = _script(
        tmp_path / "export",
        f"""
        import sys, pathlib
        sys.path.insert(0, {str(Path(__file__).resolve().parents[1])!r})
        import numpy as np
        from slam_runner.maps.files import write_map
        from slam_runner.maps.occupancy import OccupancyMap
        out = pathlib.Path(sys.argv[sys.argv.index("--output_dir") + 1])
        grid = np.zeros((30, 30), np.int8); grid[5, 5:25] = 100
        write_map(OccupancyMap(grid, 0.05, (-1.0, -1.0, 0.0)), out, "map")
    """,
    )
    config = RtabmapRunnerConfig(
        kind="rtabmap", database=database, reprocess=str(reprocess), export=str(export), map_source="export"
    )
    assert run_rtabmap(config, PARAMS).metrics.occupied_cells == 20
    broken = config.model_copy(
        update={
            "reprocess": str(
                _script(tmp_path / "broken", "import sys; print('db locked', file=sys.stderr); sys.exit(1)")
            )
        }
    )
    with pytest.raises(RunFailed, match="rtabmap-reprocess exited with status 1; stderr: db locked"):
        run_rtabmap(broken, PARAMS)
    with pytest.raises(RunFailed, match="program not found"):
        run_rtabmap(config.model_copy(update={"reprocess": "/no/rtabmap-reprocess"}), PARAMS)
    with pytest.raises(RunFailed, match="input database not found"):
        run_rtabmap(config.model_copy(update={"database": tmp_path / "none.db"}), PARAMS)


def test_runner_files_are_validated(tmp_path):
    path = tmp_path / "runners.yaml"
    path.write_text("runners:\n  gz:\n    kind: command\n    command: [echo]\n")
    assert load_runner_file(path).runners["gz"].kind == "command"
    path.write_text("runners:\n  gz:\n    kind: telepathy\n")
    with pytest.raises(RunnerFileError, match=r"runners\.yaml"):
        load_runner_file(path)
    path.write_text("runners:\n  simulator:\n    kind: command\n    command: [echo]\n")
    with pytest.raises(RunnerFileError, match="built-in"):
        load_runner_file(path)


def test_the_example_runner_files_parse():
    examples = Path(__file__).resolve().parents[1] / "examples" / "runners"
    files = sorted(examples.glob("*.yaml"))
    assert files
    for path in files:
        assert load_runner_file(path).runners
