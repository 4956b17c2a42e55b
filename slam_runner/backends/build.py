"""How a native back-end is built on a worker machine (`mogaslam rtabmap install`, `mogaslam gmapping install`):
Debian packages, a source tarball extracted once per checksum, CMake and make with a progress bar, every step's
log kept, and a stamp that says what was built from what, so a second install does nothing."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
from collections.abc import Callable, Iterable
from importlib import resources
from pathlib import Path

PERCENT = re.compile(r"^\[\s*(\d+)%\]")

Say = Callable[[str], None]


class InstallError(RuntimeError):
    """A step failed; the message says which and where its log is."""


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def shared_bridge_source() -> Path:
    """The bridge protocol's header every native bridge includes (cpp/bridge_protocol.h)."""
    return Path(str(resources.files("slam_runner.backends").joinpath("cpp")))


def bridge_sha256(folder: Path) -> str:
    """One checksum over a bridge's sources and the shared protocol's (names and contents): a change to either
    rebuilds the bridge."""
    digest = hashlib.sha256()
    for source in (folder, shared_bridge_source()):
        for path in sorted(source.iterdir()):
            if path.suffix in {".cpp", ".h", ".txt"}:
                digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def missing_packages(packages: Iterable[str]) -> list[str]:
    if shutil.which("dpkg-query") is None:
        return []  # not Debian: the configure step will say what is missing
    missing = []
    for name in packages:
        status = subprocess.run(["dpkg-query", "-W", "-f=${Status}", name], capture_output=True, text=True)
        if "install ok installed" not in status.stdout:
            missing.append(name)
    return missing


def ensure_packages(packages: Iterable[str], say: Say, logs: Path) -> None:
    missing = missing_packages(packages)
    if not missing:
        return
    command = ["apt-get", "install", "-y", "-q", *missing]
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        raise InstallError(f"missing Debian packages; run: sudo {' '.join(command)}")
    say(f"installing Debian packages: {' '.join(missing)}")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    run_logged(["apt-get", "update", "-q"], logs / "apt-update.log", env=env)
    run_logged(command, logs / "apt-install.log", env=env)


def extract(tarball: Path, sha256: str, build_root: Path, folder: str, say: Say) -> Path:
    """The tarball's one top folder `folder`, extracted under `build_root` unless this checksum already was."""
    source = build_root / folder
    marker = build_root / f"{folder}.sha256"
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


def write_stamp(path: Path, stamp: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(stamp, indent=2) + "\n")


def read_stamp(path: Path) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def run_logged(argv: list[str], log: Path, cwd: Path | None = None, env: dict[str, str] | None = None) -> None:
    with log.open("w") as out:
        code = subprocess.run(argv, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT).returncode
    if code != 0:
        raise InstallError(f"{' '.join(argv[:2])} failed (exit {code}); log {log}:\n{_tail(log)}")


def make(build: Path, jobs: int, what: str, log: Path) -> None:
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
