import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from mogaslam.credentials import worker_acl

ROOT = Path(__file__).resolve().parents[1]


def _compose_command() -> list[str] | None:
    """`docker compose` (the v2 plugin), else Debian's `docker-compose` (v1), else None."""
    if shutil.which("docker") and subprocess.run(["docker", "compose", "version"], capture_output=True).returncode == 0:
        return ["docker", "compose"]
    return ["docker-compose"] if shutil.which("docker-compose") else None


def test_compose_file_wires_valkey_api_and_scalable_workers():
    compose = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    services = compose["services"]
    assert set(services) == {"valkey", "api", "worker"}
    valkey = services["valkey"]
    assert "--appendonly" in valkey["command"] and "valkey-data:/data" in valkey["volumes"]
    assert "healthcheck" in valkey
    for name in ("api", "worker"):
        assert services[name]["environment"]["REDIS_URL"].startswith("redis://")
        assert services[name]["depends_on"]["valkey"]["condition"] == "service_healthy"
        assert "container_name" not in services[name]  # `--scale worker=N` needs unnamed containers
    assert services["worker"]["command"][:2] == ["mogaslam", "worker"]
    assert (ROOT / "Dockerfile").is_file()


def test_compose_gives_its_worker_user_the_stacks_least_privilege_acl():
    command = yaml.safe_load((ROOT / "docker-compose.yml").read_text())["services"]["valkey"]["command"]
    rules = command[command.index("--user") + 1 :]
    stack = worker_acl("worker", "PASSWORD").split()[1:]
    assert rules[:2] == stack[:2] and rules[2].startswith(">${VALKEY_WORKER_PASSWORD") and rules[3:] == stack[3:]


def test_compose_refuses_to_start_without_its_secrets():
    """No default password anywhere: every secret is `${NAME:?...}` (compose stops when it is unset)."""
    text = (ROOT / "docker-compose.yml").read_text()
    assert "change-me" not in text and ":-" not in text
    for secret in ("VALKEY_PASSWORD", "VALKEY_WORKER_PASSWORD", "MOGASLAM_API_TOKEN"):
        assert f"${{{secret}:?" in text
    services = yaml.safe_load(text)["services"]
    assert services["worker"]["environment"]["REDIS_URL"].startswith("redis://worker:")  # the restricted user
    command = services["valkey"]["command"]
    user = command[command.index("--user") :]
    assert (
        "-@all" in user
        and "~*" not in user
        and "+@all" not in user
        and not any(r.startswith("~mogaslam:s") for r in user)
    )


@pytest.mark.skipif(_compose_command() is None, reason="neither `docker compose` nor `docker-compose` is installed")
def test_compose_accepts_the_file_with_its_secrets_and_refuses_it_without():
    compose = [*_compose_command(), "-f", str(ROOT / "docker-compose.yml"), "config", "--quiet"]
    secrets = {"VALKEY_PASSWORD": "a", "VALKEY_WORKER_PASSWORD": "b", "MOGASLAM_API_TOKEN": "c"}
    clean = {k: v for k, v in os.environ.items() if k not in secrets}
    accepted = subprocess.run(compose, capture_output=True, text=True, env={**clean, **secrets})
    assert accepted.returncode == 0, accepted.stderr
    for missing in secrets:
        refused = subprocess.run(
            compose, capture_output=True, text=True, env={**clean, **{k: v for k, v in secrets.items() if k != missing}}
        )
        assert refused.returncode != 0 and f"set {missing}" in refused.stderr


def test_the_image_is_pinned_unprivileged_layered_and_health_checked():
    lines = [line.strip() for line in (ROOT / "Dockerfile").read_text().splitlines()]
    base = next(line for line in lines if line.startswith("FROM "))
    assert re.fullmatch(r"FROM python:\d+\.\d+\.\d+-slim-\w+", base), base  # a patch release, not a moving tag
    user = next(i for i, line in enumerate(lines) if line.startswith("USER "))
    assert lines[user] != "USER root" and user < next(i for i, line in enumerate(lines) if line.startswith("CMD "))
    dependencies = next(i for i, line in enumerate(lines) if "pip install --no-cache-dir -r" in line)
    first_source = next(i for i, line in enumerate(lines) if line.startswith("COPY ga "))
    assert dependencies < first_source  # a change to the source does not reinstall the dependencies
    assert any(line.startswith("HEALTHCHECK ") for line in lines) and "/healthz" in "\n".join(lines)
