"""CPU seconds of the embedded stack's processes by role, read from /proc (the benches' shared instrument)."""

from __future__ import annotations

import os
from pathlib import Path

TICKS_S = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float:
    """User + system CPU of a process and of its children it has waited for, seconds (0 if it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return sum(int(v) for v in fields[11:15]) / TICKS_S  # utime, stime, cutime, cstime


def descendants(pid: int) -> list[int]:
    """The live processes below `pid` (children, theirs, ...), from /proc's children lists."""
    found, todo = [], [pid]
    while todo:
        parent = todo.pop()
        for task in Path(f"/proc/{parent}/task").glob("*"):
            try:
                children = [int(c) for c in (task / "children").read_text().split()]
            except OSError:
                continue
            found += children
            todo += children
    return found


def tree_cpu_s(pid: int | None = None) -> float:
    """CPU seconds of a process (this one by default), of the children it has waited for, and of its live
    descendants: a worker's pooled bridge (real RTAB-Map, GMapping) lives on between runs, so the process's own
    rusage never sees its CPU."""
    pid = os.getpid() if pid is None else pid
    return cpu_s(pid) + sum(cpu_s(child) for child in descendants(pid))


def cpu_by_role(roles: dict[str, list[int]]) -> dict[str, float]:
    return {role: sum(cpu_s(pid) for pid in pids) for role, pids in roles.items()}


def service_share(cpu: dict[str, float]) -> float:
    """API + controller + Valkey CPU as a share of the workers' (what the service costs beside the runs)."""
    return (cpu.get("API", 0.0) + cpu.get("controller", 0.0) + cpu.get("Valkey", 0.0)) / cpu["workers"]
