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


def cpu_by_role(roles: dict[str, list[int]]) -> dict[str, float]:
    return {role: sum(cpu_s(pid) for pid in pids) for role, pids in roles.items()}


def service_share(cpu: dict[str, float]) -> float:
    """API + controller + Valkey CPU as a share of the workers' (what the service costs beside the runs)."""
    return (cpu.get("API", 0.0) + cpu.get("controller", 0.0) + cpu.get("Valkey", 0.0)) / cpu["workers"]
