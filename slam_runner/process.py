"""Running an external program for one evaluation: argv templates, a timeout that kills the whole process group,
and errors that say what happened (the stderr tail)."""

from __future__ import annotations

import contextlib
import os
import signal
import string
import subprocess
from dataclasses import dataclass
from pathlib import Path

STDERR_TAIL_CHARS = 600


class RunFailed(RuntimeError):
    """The program could not produce a map; the message is recorded as the evaluation's failure reason."""


@dataclass(frozen=True)
class Completed:
    returncode: int
    stdout: str
    stderr: str


def tail(text: str) -> str:
    text = text.strip()
    return text[-STDERR_TAIL_CHARS:] if text else "(no output)"


def run(
    argv: list[str],
    *,
    timeout_s: float,
    cwd: Path | None = None,
    env: dict[str, str] | None = None,
    log: Path | None = None,
) -> Completed:
    """Run argv (no shell) in its own process group; on timeout the whole group is SIGKILLed."""
    try:
        process = subprocess.Popen(
            argv,
            cwd=cwd,
            env={**os.environ, **(env or {})},
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
    except FileNotFoundError:
        raise RunFailed(f"program not found: {argv[0]!r}") from None
    except PermissionError:
        raise RunFailed(f"program not executable: {argv[0]!r}") from None
    try:
        stdout, stderr = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        _kill_group(process)
        stdout, stderr = process.communicate()
        raise RunFailed(f"timed out after {timeout_s:g} s (process group killed); stderr: {tail(stderr)}") from None
    finally:
        _kill_group(process)  # no child outlives its evaluation, even after a normal exit
    if log is not None:
        log.write_text(f"$ {' '.join(argv)}\n--- stdout\n{stdout}\n--- stderr\n{stderr}")
    return Completed(process.returncode, stdout, stderr)


def _kill_group(process: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(process.pid, signal.SIGKILL)


def check(result: Completed, what: str) -> None:
    if result.returncode != 0:
        raise RunFailed(f"{what} exited with status {result.returncode}; stderr: {tail(result.stderr)}")


class _Template(string.Formatter):
    """str.format for argv templates: `{name}` and `{param[Kp/MaxDepth]}` only, no attribute access."""

    def get_field(self, field_name: str, args, kwargs):
        if "." in field_name.split("[", 1)[0]:
            raise RunFailed(f"template field {field_name!r}: attribute access is not allowed")
        return super().get_field(field_name, args, kwargs)


def render(template: list[str], values: dict, params: dict[str, float | int]) -> list[str]:
    """The argv for one evaluation. An element that is exactly `{params}` expands to `--Name value` pairs."""
    formatter = _Template()
    argv: list[str] = []
    for element in template:
        if element == "{params}":
            for name, value in params.items():
                argv += [f"--{name}", str(value)]
            continue
        try:
            argv.append(formatter.format(element, param=params, **values))
        except (KeyError, IndexError) as exc:
            raise RunFailed(f"template {element!r}: unknown placeholder {exc}") from None
    return argv
