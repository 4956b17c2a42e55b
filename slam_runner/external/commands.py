"""Real mapping runs through external programs: RTAB-Map's reprocess/export tools, and any command pipeline
(ROS + Gazebo + explore_lite + map_saver, or a robot). Configured on the worker's machine only; a job supplies
nothing but parameter values and a seed.
"""

from __future__ import annotations

import re
import tempfile
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from slam_runner import process
from slam_runner.backends.rtabmap.tools import RtabmapTools, export, g2_map, reprocess
from slam_runner.maps.codec import zlib_from_map
from slam_runner.maps.files import MapFileError, read_map
from slam_runner.maps.metrics import MapMetrics, map_metrics
from slam_runner.maps.occupancy import OccupancyMap


class LogEta(BaseModel):
    """η the way the thesis read rtabmap_ros logs: the mean over local maps of occupied / total cells."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    file: str = Field(description="log file, a template ({out} is the output directory)")
    pattern: str = Field(description="regex with named groups `occupied` and `total` (or `eta`), one match per map")


class _RunnerBase(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    timeout_s: float = Field(default=1800.0, gt=0, le=7 * 86_400)
    workdir: Path | None = None
    env: dict[str, str] = Field(default_factory=dict)
    robot: bool = False
    """A physical robot: one evaluation at a time on this machine, optionally confirmed by a person."""


class CommandRunnerConfig(_RunnerBase):
    """Any pipeline as an argv template (a list, no shell). Placeholders: {out} (a fresh output directory),
    {seed}, {study}, {generation}, {candidate}, {attempt}, {param[NAME]}; an element that is exactly {params}
    becomes `--NAME value` for every parameter."""

    kind: Literal["command"]
    command: list[str] = Field(min_length=1)
    map: str = Field(default="{out}/map.yaml", description="the map_server YAML (or PGM) the command must write")
    eta_from_log: LogEta | None = None


class RtabmapRunnerConfig(_RunnerBase):
    """Thesis setup 1: `rtabmap-reprocess --Name value ... input.db output.db` on a database recorded once."""

    kind: Literal["rtabmap"]
    database: Path
    reprocess: str = "rtabmap-reprocess"
    export: str = "rtabmap-export"
    map_source: Literal["g2", "export"] = "g2"
    """g2: `-g2` writes `output_map.pgm` (0/89/178, no YAML); export: `rtabmap-export --map` (0.23.1+) writes a
    ROS-style PGM + YAML."""
    resolution_m: float = Field(default=0.05, gt=0, le=1)
    """Grid/CellSize, needed for g2 maps, which carry no YAML."""


class ExternalResult(BaseModel):
    metrics: MapMetrics
    objectives: dict[str, float]
    map_pgm_zlib: str
    log_eta: float | None = None


def _measure(occupancy: OccupancyMap, log_eta: float | None) -> ExternalResult:
    metrics = map_metrics(occupancy)
    objectives = metrics.objectives()
    if log_eta is not None:
        objectives["eta"] = log_eta
    return ExternalResult(
        metrics=metrics, objectives=objectives, map_pgm_zlib=zlib_from_map(occupancy), log_eta=log_eta
    )


def eta_from_log(text: str, spec: LogEta) -> float:
    values = []
    for match in re.finditer(spec.pattern, text):
        groups = match.groupdict()
        if groups.get("eta") is not None:
            values.append(float(groups["eta"]))
        elif groups.get("occupied") is not None and groups.get("total"):
            values.append(float(groups["occupied"]) / float(groups["total"]))
    if not values:
        raise process.RunFailed(f"no local-map statistics matched {spec.pattern!r} in {spec.file}")
    return sum(values) / len(values)


def run_command(config: CommandRunnerConfig, params: dict[str, float | int], values: dict) -> ExternalResult:
    """Run the configured command for one candidate and measure the map it wrote."""
    with tempfile.TemporaryDirectory(prefix="mogaslam-run-", dir=config.workdir) as out:
        fields = {**values, "out": out}
        argv = process.render(config.command, fields, params)
        result = process.run(
            argv, timeout_s=config.timeout_s, cwd=config.workdir, env=config.env, log=Path(out) / "command.log"
        )
        process.check(result, Path(argv[0]).name)
        map_path = Path(process.render([config.map], fields, params)[0])
        if not map_path.is_file():
            raise process.RunFailed(
                f"the command finished but wrote no map at {map_path}; stderr: {process.tail(result.stderr)}"
            )
        try:
            occupancy = read_map(map_path)
        except MapFileError as exc:
            raise process.RunFailed(str(exc)) from None
        log_eta = None
        if config.eta_from_log is not None:
            log_path = Path(process.render([config.eta_from_log.file], fields, params)[0])
            text = log_path.read_text(errors="replace") if log_path.is_file() else result.stdout + result.stderr
            log_eta = eta_from_log(text, config.eta_from_log)
        return _measure(occupancy, log_eta)


def run_rtabmap(config: RtabmapRunnerConfig, params: dict[str, float | int]) -> ExternalResult:
    """Reprocess the recorded database with the candidate's parameters and read the 2D grid it produced."""
    tools = RtabmapTools(config.reprocess, config.export, config.env, config.timeout_s)
    with tempfile.TemporaryDirectory(prefix="mogaslam-rtabmap-", dir=config.workdir) as tmp:
        out = Path(tmp)
        g2 = config.map_source == "g2"
        reprocess(tools, params, config.database, out, g2=g2, cwd=config.workdir)
        occupancy = g2_map(out, config.resolution_m) if g2 else export(tools, out, "map")
        return _measure(occupancy, None)
