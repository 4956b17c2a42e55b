"""RTAB-Map's command-line tools as the thesis ran them: `rtabmap-reprocess` of a recorded database with a
candidate's parameters, then its `-g2` map, or `rtabmap-export --map` of the database it wrote.

Used by setup 1 with the installed RTAB-Map (runs.rtabmap, which reads the map and graph from the output
database itself: backends.rtabmap.database) and by the `kind: rtabmap` runner a worker's owner configures
(external.commands): one command line, one way to read what the tools wrote.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from slam_runner.backends.launch import NAME_PATTERN, rtabmap_text
from slam_runner.maps.files import MapFileError, read_map, read_rtabmap_g2_pgm
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.process import RunFailed, check, run, tail

G2_MAP = "output_map.pgm"  # what `-g2` writes beside output.db (0/89/178 classes, no YAML)


@dataclass(frozen=True)
class RtabmapTools:
    """Where the two tools are and what they run with."""

    reprocess: str
    export: str
    env: dict[str, str] | None = None
    timeout_s: float = 600.0


def reprocess_argv(
    reprocess: str,
    params: dict[str, float | int | bool],
    database: Path,
    output: Path,
    *,
    g2: bool = True,
    into_database: bool = False,
) -> list[str]:
    """The thesis's command: `rtabmap-reprocess [-g2 [-db]] --Name value ... in.db out.db`, names sorted. A value
    comes after its `--Name`, and a name must be RTAB-Map's `Group/Name`, so neither can be read as an option.
    `-db` saves the `-g2` map in out.db instead of a PGM beside it."""
    malformed = sorted(name for name in params if not NAME_PATTERN.match(name))
    if malformed:
        raise ValueError(f"not an RTAB-Map parameter name (Group/Name): {', '.join(malformed)}")
    argv = [reprocess, *(["-g2"] if g2 else []), *(["-db"] if g2 and into_database else [])]
    for name in sorted(params):
        argv += [f"--{name}", rtabmap_text(params[name])]
    return [*argv, str(database), str(output)]


def export_argv(export: str, database: Path, out_dir: Path, stem: str, *, poses: bool = False) -> list[str]:
    """`rtabmap-export --map [--poses --poses_format 11] --output_dir OUT --output STEM db`."""
    argv = [export, "--map", *(["--poses", "--poses_format", "11"] if poses else [])]
    return [*argv, "--output_dir", str(out_dir), "--output", stem, str(database)]


def reprocess(
    tools: RtabmapTools,
    params: dict[str, float | int | bool],
    database: Path,
    out_dir: Path,
    *,
    g2: bool,
    into_database: bool = False,
    cwd: Path | None = None,
) -> str:
    """Reprocess `database` into `out_dir`/output.db (and the -g2 map beside it, or with `into_database` in it);
    answers the tool's output."""
    if not database.is_file():
        raise RunFailed(f"input database not found: {database}")
    argv = reprocess_argv(tools.reprocess, params, database, out_dir / "output.db", g2=g2, into_database=into_database)
    done = run(argv, timeout_s=tools.timeout_s, cwd=cwd or out_dir, env=tools.env)
    check(done, "rtabmap-reprocess")
    if g2 and not into_database and not (out_dir / G2_MAP).is_file():
        raise RunFailed(f"rtabmap-reprocess -g2 wrote no {G2_MAP}; output: {tail(done.stdout + done.stderr)}")
    return done.stdout


def g2_map(out_dir: Path, resolution_m: float) -> OccupancyMap:
    """The map `-g2` wrote (it carries no YAML, so the cell size is the one RTAB-Map ran with)."""
    return _read(lambda: read_rtabmap_g2_pgm(out_dir / G2_MAP, resolution_m))


def export(tools: RtabmapTools, out_dir: Path, stem: str, *, poses: bool = False) -> OccupancyMap:
    """`rtabmap-export --map` of `out_dir`/output.db: the ROS-style map it writes as `stem`.yaml (and, with
    `poses`, `stem`_poses.txt in format 11)."""
    argv = export_argv(tools.export, out_dir / "output.db", out_dir, stem, poses=poses)
    exported = run(argv, timeout_s=tools.timeout_s, cwd=out_dir, env=tools.env)
    check(exported, "rtabmap-export")
    yaml_path = out_dir / f"{stem}.yaml"
    if not yaml_path.is_file():
        raise RunFailed(f"rtabmap-export --map wrote no {yaml_path.name}; output: {tail(exported.stdout)}")
    return _read(lambda: read_map(yaml_path))


def _read(reader) -> OccupancyMap:
    """A map file the tools wrote, its defects a failed run rather than a crash."""
    try:
        return reader()
    except MapFileError as exc:
        raise RunFailed(str(exc)) from None
