"""Other hosts on this machine: a network namespace per host, joined to this one by a veth pair.

A `RemoteHost` is what a worker on another machine sees: its own network stack, reaching this machine only over
its link (this side `HOST_SIDE_ADDRESS`, its side `address`), never over this machine's loopback. Taking the link
down is a partition (packets are dropped, connections stay open, as when a switch or cable fails); a host whose
link never comes back is a machine that is gone. Needs root (`ip netns`, from iproute2); loopback and our own
namespaces only, all removed at the end.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True, timeout=30)


def namespaces_available() -> str | None:
    """Why network namespaces cannot be made here, or None when they can."""
    if shutil.which("ip") is None:
        return "iproute2's `ip` is not installed"
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"mogaslam-probe-{os.getpid()}"
    try:
        _ip("netns", "add", probe)
    except subprocess.CalledProcessError as exc:
        return f"`ip netns add` failed: {exc.stderr.strip()}"
    _ip("netns", "del", probe)
    return None


class RemoteHost:
    """A namespace `name` at 10.213.{subnet}.2/24; this machine is 10.213.{subnet}.1 on the other end."""

    def __init__(self, name: str, subnet: int) -> None:
        self.name = name
        self.address = f"10.213.{subnet}.2"
        self.host_side_address = f"10.213.{subnet}.1"
        tag = f"{os.getpid() % 100000}{subnet}"
        self.host_link, self.remote_link = f"mgh{tag}", f"mgr{tag}"  # ≤ 15 characters, unique per run
        self.processes: list[subprocess.Popen] = []

    def create(self) -> RemoteHost:
        _ip("netns", "add", self.name)
        _ip("link", "add", self.host_link, "type", "veth", "peer", "name", self.remote_link)
        _ip("link", "set", self.remote_link, "netns", self.name)
        _ip("addr", "add", f"{self.host_side_address}/24", "dev", self.host_link)
        _ip("link", "set", self.host_link, "up")
        self.inside("addr", "add", f"{self.address}/24", "dev", self.remote_link)
        self.inside("link", "set", self.remote_link, "up")
        self.inside("link", "set", "lo", "up")
        return self

    def inside(self, *args: str) -> None:
        _ip("netns", "exec", self.name, "ip", *args)

    def spawn(self, argv: list[str], log: Path, env: dict[str, str]) -> subprocess.Popen:
        """A process on this host (its own process group, so it can be killed with its children)."""
        with log.open("ab") as out:
            process = subprocess.Popen(
                ["ip", "netns", "exec", self.name, *argv],
                env=env,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        self.processes.append(process)
        return process

    def link(self, up: bool) -> None:
        """Cable in or out: down drops every packet both ways (the remote side loses its carrier too)."""
        _ip("link", "set", self.host_link, "up" if up else "down")

    def destroy(self) -> None:
        for process in self.processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        subprocess.run(["ip", "link", "del", self.host_link], capture_output=True, timeout=30)
        subprocess.run(["ip", "netns", "del", self.name], capture_output=True, timeout=30)


@contextmanager
def remote_host(subnet: int) -> Iterator[RemoteHost]:
    host = RemoteHost(f"mogaslam-host{subnet}-{os.getpid()}", subnet)
    try:
        yield host.create()
    finally:
        host.destroy()
