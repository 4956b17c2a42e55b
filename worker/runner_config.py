"""The worker machine's runner configuration: a YAML file given to `mogaslam worker --runners FILE`.

    runners:
      gazebo_vm:                 # the name a study uses; its queue is mogaslam-gazebo_vm
        kind: command
        command: [...]           # argv template, no shell
        map: "{out}/map.yaml"
        timeout_s: 1800
      reprocess:
        kind: rtabmap
        database: /data/default.db

It never travels over HTTP: clients choose a runner by name and send parameter values, nothing else.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import yaml
from pydantic import BaseModel, ConfigDict, Field, StringConstraints, ValidationError

from slam_runner.external.commands import CommandRunnerConfig, RtabmapRunnerConfig

RunnerName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_\-]{1,64}$")]
RunnerConfig = Annotated[CommandRunnerConfig | RtabmapRunnerConfig, Field(discriminator="kind")]


class RunnerFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    runners: dict[RunnerName, RunnerConfig] = Field(min_length=1)


class RunnerFileError(ValueError):
    pass


def load_runner_file(path: Path | str) -> RunnerFile:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise RunnerFileError(f"{path}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise RunnerFileError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    try:
        parsed = RunnerFile.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
        raise RunnerFileError(f"{path}: {problems}") from None
    if "simulator" in parsed.runners:
        raise RunnerFileError(f"{path}: 'simulator' is the built-in runner's name; choose another")
    return parsed
