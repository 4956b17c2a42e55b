"""`mogaslam rtabmap install`: build RTAB-Map 0.23.8 and mogaslam's bridge under a prefix mogaslam finds itself.

Steps, each skipped when already done (a second run does nothing):
1. Debian packages the build needs (apt-get as root; otherwise the command to run is printed);
2. the source: `--src TARBALL` (the 0.23.8 source tarball, as the README's install step gives it) or the 0.23.8
   release tarball from GitHub;
3. CMake configure with everything optional off (`configure_options`), `make`, `make install`,
   with a progress bar fed by make's own percentages;
4. the bridge (slam_runner/backends/rtabmap/cpp), built with `find_package(RTABMap)` against that prefix;
5. a stamp (`mogaslam-install.json`) recording the sha256 of the source, of the configure options and of the
   bridge's source, so whatever changed is rebuilt (make is incremental) and nothing else is, and how long each
   step took (`python bench/rtabmap.py` prints it).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import time
import urllib.request
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION, RtabmapInstall, default_prefix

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
PERCENT = re.compile(r"^\[\s*(\d+)%\]")

Say = Callable[[str], None]


class InstallError(RuntimeError):
    """A step failed; the message says which and where its log is."""


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def bridge_source() -> Path:
    return Path(str(resources.files("slam_runner.backends.rtabmap").joinpath("cpp")))


def bridge_sha256() -> str:
    digest = hashlib.sha256()
    for path in sorted(bridge_source().iterdir()):
        if path.suffix in {".cpp", ".txt"}:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


# --- steps --------------------------------------------------------------------------------------------------


def missing_packages() -> list[str]:
    if shutil.which("dpkg-query") is None:
        return []  # not Debian: the configure step will say what is missing
    missing = []
    for name in APT_PACKAGES:
        status = subprocess.run(["dpkg-query", "-W", "-f=${Status}", name], capture_output=True, text=True)
        if "install ok installed" not in status.stdout:
            missing.append(name)
    return missing


def ensure_packages(say: Say, logs: Path) -> None:
    missing = missing_packages()
    if not missing:
        return
    command = ["apt-get", "install", "-y", "-q", *missing]
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        raise InstallError(f"missing Debian packages; run: sudo {' '.join(command)}")
    say(f"installing Debian packages: {' '.join(missing)}")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    _run(["apt-get", "update", "-q"], logs / "apt-update.log", env=env)
    _run(command, logs / "apt-install.log", env=env)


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


def extract(tarball: Path, sha256: str, build_root: Path, say: Say) -> Path:
    source = build_root / f"rtabmap-{RTABMAP_VERSION}"
    marker = build_root / "source.sha256"
    if source.joinpath("CMakeLists.txt").is_file() and marker.is_file() and marker.read_text() == sha256:
        return source
    say(f"extracting {tarball.name}")
    shutil.rmtree(source, ignore_errors=True)
    build_root.mkdir(parents=True, exist_ok=True)
    with tarfile.open(tarball) as archive:
        top = {m.name.split("/", 1)[0] for m in archive.getmembers()}
        if top != {source.name}:
            raise InstallError(f"{tarball}: expected one folder {source.name}/, found {sorted(top)[:3]}")
        archive.extractall(build_root, filter="data")
    marker.write_text(sha256)
    return source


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
    source, marker = build_root / f"rtabmap-{RTABMAP_VERSION}", build_root / "source.sha256"
    if source.joinpath("CMakeLists.txt").is_file() and marker.is_file():
        return source, marker.read_text().strip()
    return None, None


def build_rtabmap(source: Path, build: Path, prefix: Path, jobs: int, say: Say, logs: Path) -> None:
    build.mkdir(parents=True, exist_ok=True)
    say("configuring RTAB-Map")
    _run(["cmake", str(source), *configure_options(prefix)], logs / "rtabmap-cmake.log", cwd=build)
    _make(build, jobs, f"building RTAB-Map {RTABMAP_VERSION}", logs / "rtabmap-make.log")
    _run(["make", "install"], logs / "rtabmap-install.log", cwd=build)


def build_bridge(build: Path, prefix: Path, jobs: int, say: Say, logs: Path) -> None:
    configs = sorted(prefix.glob("lib*/rtabmap-*/RTABMapConfig.cmake")) + sorted(prefix.glob("**/RTABMapConfig.cmake"))
    if not configs:
        raise InstallError(f"no RTABMapConfig.cmake under {prefix}: the RTAB-Map install did not finish")
    say("building the bridge")
    shutil.rmtree(build, ignore_errors=True)
    _run(
        [
            "cmake", "-S", str(bridge_source()), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
            f"-DRTABMap_DIR={configs[0].parent}", f"-DCMAKE_INSTALL_PREFIX={prefix}",
            f"-DCMAKE_INSTALL_RPATH={prefix / 'lib'}",
        ],
        logs / "bridge-cmake.log",
    )  # fmt: skip
    _make(build, jobs, "building the bridge", logs / "bridge-make.log")
    _run(["make", "install"], logs / "bridge-install.log", cwd=build)


# --- the command ----------------------------------------------------------------------------------------------


def install(src: Path | None = None, prefix: Path | None = None, jobs: int | None = None, say: Say = print) -> Path:
    """Install RTAB-Map and the bridge (each only if needed); returns the prefix."""
    prefix = (prefix or default_prefix()).expanduser().resolve()
    build_root = prefix.parent / f"{prefix.name}-build"  # beside the prefix: the machine's build, not a stack's
    logs = build_root / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    jobs = jobs or os.cpu_count() or 2
    stamp_path = prefix / "mogaslam-install.json"
    stamp = json.loads(stamp_path.read_text()) if stamp_path.is_file() else {}
    bridge_hash = bridge_sha256()
    found = RtabmapInstall(prefix)
    source_sha = _sha256(src) if src is not None and src.is_file() else stamp.get("source_sha256")
    rtabmap_done = (
        found.has_rtabmap()
        and source_sha is not None
        and stamp.get("source_sha256") == source_sha
        and stamp.get("configure_sha256") == configure_sha256(prefix)
    )
    if rtabmap_done and found.has_bridge() and stamp.get("bridge_sha256") == bridge_hash:
        say(f"RTAB-Map {RTABMAP_VERSION} and the bridge are installed in {prefix}: nothing to do")
        return prefix
    timings = dict(stamp.get("seconds", {}))
    started = time.monotonic()
    ensure_packages(say, logs)
    timings["packages"] = round(time.monotonic() - started, 1)
    if not rtabmap_done:
        started = time.monotonic()
        source, source_sha = _extracted(build_root) if src is None else (None, None)
        if source is None:
            tarball = fetch_source(src, build_root / "downloads", say)
            source_sha = _sha256(tarball)
            source = extract(tarball, source_sha, build_root, say)
        build_rtabmap(source, build_root / "build", prefix, jobs, say, logs)
        timings["rtabmap"] = round(time.monotonic() - started, 1)
        stamp = {"rtabmap": RTABMAP_VERSION, "source_sha256": source_sha, "configure_sha256": configure_sha256(prefix)}
        _write_stamp(stamp_path, {**stamp, "seconds": timings})
    started = time.monotonic()
    build_bridge(build_root / "bridge", prefix, jobs, say, logs)
    timings["bridge"] = round(time.monotonic() - started, 1)
    _write_stamp(stamp_path, {**stamp, "bridge_sha256": bridge_hash, "seconds": timings})
    version = found.check()
    say(f"installed: {version} in {prefix}")
    return prefix


def _write_stamp(path: Path, stamp: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(stamp, indent=2) + "\n")


# --- processes ----------------------------------------------------------------------------------------------


def _run(argv: list[str], log: Path, cwd: Path | None = None, env: dict[str, str] | None = None) -> None:
    with log.open("w") as out:
        code = subprocess.run(argv, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT).returncode
    if code != 0:
        raise InstallError(f"{' '.join(argv[:2])} failed (exit {code}); log {log}:\n{_tail(log)}")


def _make(build: Path, jobs: int, what: str, log: Path) -> None:
    """`make -jN` with a progress bar from make's own [ NN%] lines."""
    from tqdm import tqdm

    with log.open("w") as out, tqdm(total=100, desc=what, unit="%", file=sys.stderr, mininterval=2) as bar:
        process = subprocess.Popen(
            ["make", f"-j{jobs}"], cwd=build, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        assert process.stdout is not None
        for line in process.stdout:
            out.write(line)
            match = PERCENT.match(line)
            if match and int(match.group(1)) > bar.n:
                bar.update(int(match.group(1)) - bar.n)
        code = process.wait()
    if code != 0:
        raise InstallError(f"{what}: make failed (exit {code}); log {log}:\n{_tail(log)}")


def _tail(log: Path, lines: int = 15) -> str:
    return "\n".join(log.read_text(errors="replace").splitlines()[-lines:])
