import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def _compose_available() -> bool:
    if shutil.which("docker") is None:
        return False
    return subprocess.run(["docker", "compose", "version"], capture_output=True).returncode == 0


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
    assert "~rq:*" in user and "-@dangerous" in user and "~*" not in user


@pytest.mark.skipif(
    not _compose_available(), reason="no `docker compose` here (the docker client has no compose plugin)"
)
def test_docker_compose_config_accepts_the_file():
    result = subprocess.run(
        ["docker", "compose", "-f", str(ROOT / "docker-compose.yml"), "config", "--quiet"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
