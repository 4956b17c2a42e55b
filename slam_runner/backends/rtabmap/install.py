"""`mogaslam rtabmap install`: build RTAB-Map 0.23.8 and mogaslam's bridge under a prefix mogaslam finds itself.

Steps, each skipped when already done (a second run does nothing):
1. Debian packages the build needs (apt-get as root; otherwise the command to run is printed);
2. the source: `--src TARBALL` (the 0.23.8 source tarball, as the README's install step gives it) or the 0.23.8
   release tarball from GitHub;
3. mogaslam's few changes to the source (backends.rtabmap.patches: FLANN seeded as 0.19's was, the close
   pause optional), then CMake configure with everything optional off (`configure_options`), `make`,
   `make install`, with a progress bar fed by make's own percentages;
4. the bridge (slam_runner/backends/rtabmap/cpp), built with `find_package(RTABMap)` against that prefix;
5. a stamp (`mogaslam-install.json`) recording the sha256 of the source, of the patches, of the configure
   options and of the bridge's source, so whatever changed is rebuilt (make is incremental) and nothing else is,
   and how long each step took (`python bench/rtabmap.py` prints it).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
import urllib.request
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
from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION, RtabmapInstall, default_prefix
from slam_runner.backends.rtabmap.patches import PatchFailed, apply, patches_sha256

RELEASE_URL = f"https://github.com/introlab/rtabmap/archive/refs/tags/{RTABMAP_VERSION}.tar.gz"
APT_PACKAGES = ("cmake", "g++", "make", "libopencv-dev", "libpcl-dev", "libsqlite3-dev", "zlib1g-dev")
CMAKE_OPTIONS_OFF = [
    "WITH_QT",
    "BUILD_APP",
    "BUILD_EXAMPLES",
    "WITH_PDAL",
    "WITH_FREENECT",
    "WITH_FREENECT2",
    "WITH_K4W2",
    "WITH_K4A",
    "WITH_OPENNI",
    "WITH_OPENNI2",
    "WITH_DC1394",
    "WITH_G2O",
    "WITH_GTSAM",
    "WITH_MRPT",
    "WITH_POINTMATCHER",
    "WITH_FLYCAPTURE2",
    "WITH_ZED",
    "WITH_ZEDOC",
    "WITH_REALSENSE",
    "WITH_REALSENSE_SLAM",
    "WITH_REALSENSE2",
    "WITH_MYNTEYE",
    "WITH_OCTOMAP",
    "WITH_FASTCV",
    "WITH_OPENGV",
]


def bridge_source() -> Path:
    return Path(str(resources.files("slam_runner.backends.rtabmap").joinpath("cpp")))


def rtabmap_bridge_sha256() -> str:
    return bridge_sha256(bridge_source())


# --- steps --------------------------------------------------------------------------------------------------


def fetch_source(src: Path | None, downloads: Path, say: Say) -> Path:
    if src is not None:
        if not src.is_file():
            raise InstallError(f"--src {src}: no such file")
        return src
    target = downloads / f"rtabmap-{RTABMAP_VERSION}.tar.gz"
    if not target.is_file():
        say(f"downloading {RELEASE_URL}")
        downloads.mkdir(parents=True, exist_ok=True)
        partial = target.with_suffix(".part")
        try:
            with urllib.request.urlopen(RELEASE_URL, timeout=60) as response, partial.open("wb") as out:
                shutil.copyfileobj(response, out)
        except OSError as exc:
            raise InstallError(f"cannot download {RELEASE_URL} ({exc}); pass --src TARBALL instead") from None
        partial.rename(target)
    return target


def configure_options(prefix: Path) -> list[str]:
    """RTAB-Map's CMake options: everything optional off; installed programs find the prefix's libraries."""
    return [
        "-DCMAKE_BUILD_TYPE=Release",
        *(f"-D{name}=OFF" for name in CMAKE_OPTIONS_OFF),
        f"-DCMAKE_INSTALL_PREFIX={prefix}",
        f"-DCMAKE_INSTALL_RPATH={prefix / 'lib'}",
    ]


def configure_sha256(prefix: Path) -> str:
    return hashlib.sha256("\0".join(configure_options(prefix)).encode()).hexdigest()


def _extracted(build_root: Path) -> tuple[Path | None, str | None]:
    """The source already extracted by an earlier install (and its tarball's sha256), if any."""
    source = build_root / f"rtabmap-{RTABMAP_VERSION}"
    marker = build_root / f"{source.name}.sha256"
    if not marker.is_file():
        marker = build_root / "source.sha256"  # where an earlier version kept it
    if source.joinpath("CMakeLists.txt").is_file() and marker.is_file():
        return source, marker.read_text().strip()
    return None, None


def _patch(source: Path, say: Say) -> None:
    try:
        changed = apply(source)
    except PatchFailed as exc:
        raise InstallError(f"cannot patch RTAB-Map's source in {source}: {exc}") from None
    if changed:
        say(f"patched {', '.join(changed)}")


def build_rtabmap(source: Path, build: Path, prefix: Path, jobs: int, say: Say, logs: Path) -> None:
    build.mkdir(parents=True, exist_ok=True)
    say("configuring RTAB-Map")
    run_logged(["cmake", str(source), *configure_options(prefix)], logs / "rtabmap-cmake.log", cwd=build)
    make(build, jobs, f"building RTAB-Map {RTABMAP_VERSION}", logs / "rtabmap-make.log")
    run_logged(["make", "install"], logs / "rtabmap-install.log", cwd=build)


def build_bridge(build: Path, prefix: Path, jobs: int, say: Say, logs: Path) -> None:
    configs = sorted(prefix.glob("lib*/rtabmap-*/RTABMapConfig.cmake")) + sorted(prefix.glob("**/RTABMapConfig.cmake"))
    if not configs:
        raise InstallError(f"no RTABMapConfig.cmake under {prefix}: the RTAB-Map install did not finish")
    say("building the bridge")
    shutil.rmtree(build, ignore_errors=True)
    run_logged(
        [
            "cmake", "-S", str(bridge_source()), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
            f"-DRTABMap_DIR={configs[0].parent}", f"-DCMAKE_INSTALL_PREFIX={prefix}",
            f"-DCMAKE_INSTALL_RPATH={prefix / 'lib'}",
        ],
        logs / "bridge-cmake.log",
    )  # fmt: skip
    make(build, jobs, "building the bridge", logs / "bridge-make.log")
    run_logged(["make", "install"], logs / "bridge-install.log", cwd=build)


# --- the command ----------------------------------------------------------------------------------------------


def install(src: Path | None = None, prefix: Path | None = None, jobs: int | None = None, say: Say = print) -> Path:
    """Install RTAB-Map and the bridge (each only if needed); returns the prefix."""
    prefix = (prefix or default_prefix()).expanduser().resolve()
    build_root = prefix.parent / f"{prefix.name}-build"  # beside the prefix: the machine's build, not a stack's
    logs = build_root / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    jobs = jobs or os.cpu_count() or 2
    stamp_path = prefix / "mogaslam-install.json"
    stamp = read_stamp(stamp_path)
    bridge_hash = rtabmap_bridge_sha256()
    found = RtabmapInstall(prefix)
    source_sha = sha256_of(src) if src is not None and src.is_file() else stamp.get("source_sha256")
    rtabmap_done = (
        found.has_rtabmap()
        and source_sha is not None
        and stamp.get("source_sha256") == source_sha
        and stamp.get("configure_sha256") == configure_sha256(prefix)
        and stamp.get("patches_sha256") == patches_sha256()
    )
    if rtabmap_done and found.has_bridge() and stamp.get("bridge_sha256") == bridge_hash:
        say(f"RTAB-Map {RTABMAP_VERSION} and the bridge are installed in {prefix}: nothing to do")
        return prefix
    timings = dict(stamp.get("seconds", {}))
    started = time.monotonic()
    ensure_packages(APT_PACKAGES, say, logs)
    timings["packages"] = round(time.monotonic() - started, 1)
    if not rtabmap_done:
        started = time.monotonic()
        source, source_sha = _extracted(build_root) if src is None else (None, None)
        if source is None:
            tarball = fetch_source(src, build_root / "downloads", say)
            source_sha = sha256_of(tarball)
            source = extract(tarball, source_sha, build_root, f"rtabmap-{RTABMAP_VERSION}", say)
        _patch(source, say)
        build_rtabmap(source, build_root / "build", prefix, jobs, say, logs)
        timings["rtabmap"] = round(time.monotonic() - started, 1)
        stamp = {
            "rtabmap": RTABMAP_VERSION,
            "source_sha256": source_sha,
            "configure_sha256": configure_sha256(prefix),
            "patches_sha256": patches_sha256(),
        }
        write_stamp(stamp_path, {**stamp, "seconds": timings})
    started = time.monotonic()
    build_bridge(build_root / "bridge", prefix, jobs, say, logs)
    timings["bridge"] = round(time.monotonic() - started, 1)
    write_stamp(stamp_path, {**stamp, "bridge_sha256": bridge_hash, "seconds": timings})
    version = found.check()
    say(f"installed: {version} in {prefix}")
    return prefix
