"""`mogaslam gmapping install`: build GMapping's core and mogaslam's bridge under a prefix mogaslam finds itself.

Steps, each skipped when already done (a second run does nothing): the Debian packages a C++ build needs; the
source (`--src TARBALL`: the vendored openslam_gmapping tree, 107 kB; it is not downloaded); one CMake project
(cpp/CMakeLists.txt) that compiles GMapping's libraries and the bridge together, without catkin or ROS; a stamp
(`mogaslam-install.json`) with the sha256 of the source and of the bridge's source, and how long each step took.
"""

from __future__ import annotations

import os
import shutil
import time
from importlib import resources
from pathlib import Path

from slam_runner.backends.build import (
    InstallError,
    Say,
    bridge_sha256,
    ensure_packages,
    extract,
    make,
    read_stamp,
    run_logged,
    sha256_of,
    write_stamp,
)
from slam_runner.backends.gmapping.locate import GMAPPING_SOURCE, GmappingInstall, default_prefix

APT_PACKAGES = ("cmake", "g++", "make")


def bridge_source() -> Path:
    return Path(str(resources.files("slam_runner.backends.gmapping").joinpath("cpp")))


def install(src: Path | None, prefix: Path | None = None, jobs: int | None = None, say: Say = print) -> Path:
    """Build GMapping and the bridge (only if the source or the bridge changed); returns the prefix."""
    prefix = (prefix or default_prefix()).expanduser().resolve()
    build_root = prefix.parent / f"{prefix.name}-build"
    logs = build_root / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    stamp_path = prefix / "mogaslam-install.json"
    stamp = read_stamp(stamp_path)
    if src is not None and not src.is_file():
        raise InstallError(f"--src {src}: no such file")
    source_sha = sha256_of(src) if src is not None else stamp.get("source_sha256")
    if source_sha is None:
        raise InstallError(f"give the source: mogaslam gmapping install --src {GMAPPING_SOURCE}-src.tar.gz")
    bridge_sha = bridge_sha256(bridge_source())
    done = GmappingInstall(prefix).complete() and stamp.get("source_sha256") == source_sha
    if done and stamp.get("bridge_sha256") == bridge_sha:
        say(f"GMapping ({GMAPPING_SOURCE}) and the bridge are installed in {prefix}: nothing to do")
        return prefix
    timings: dict[str, float] = {}
    started = time.monotonic()
    ensure_packages(APT_PACKAGES, say, logs)
    timings["packages"] = round(time.monotonic() - started, 1)
    started = time.monotonic()
    source = build_root / GMAPPING_SOURCE
    if src is not None:
        source = extract(src, source_sha, build_root, GMAPPING_SOURCE, say)
    elif not source.is_dir():
        raise InstallError(f"the extracted source is gone from {build_root}: pass --src again")
    build = build_root / "bridge"
    shutil.rmtree(build, ignore_errors=True)
    say("configuring GMapping and the bridge")
    configure = [
        "cmake", "-S", str(bridge_source()), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
        f"-DGMAPPING_SOURCE={source}", f"-DCMAKE_INSTALL_PREFIX={prefix}",
    ]  # fmt: skip
    run_logged(configure, logs / "bridge-cmake.log")
    make(build, jobs or os.cpu_count() or 2, "building GMapping and the bridge", logs / "bridge-make.log")
    run_logged(["make", "install"], logs / "bridge-install.log", cwd=build)
    timings["bridge"] = round(time.monotonic() - started, 1)
    write_stamp(stamp_path, {"source_sha256": source_sha, "bridge_sha256": bridge_sha, "seconds": timings})
    say(f"installed: GMapping ({GMAPPING_SOURCE}) and {GmappingInstall(prefix).binary().name} in {prefix}")
    return prefix
