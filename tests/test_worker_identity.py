"""Attacks with a worker credential that must fail (issue: a worker credential is not a key to the house): forged
outcomes for jobs another worker holds, jobs altered in the queue, and everything beyond what an rq worker needs.
A real stack (Valkey with the stack's ACL, the API and its controller); the honest worker is a `mogaslam worker`
process on the stack's own credential (`local`), the attacker a client on another (`worker`, or one made with
`mogaslam worker-credential`)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from collections.abc import Iterator

import pytest
import redis
from conftest import free_port, wait_until
from rq.job import Job
from rq.serializers import JSONSerializer

from mogaslam.client import Client
from mogaslam.embedded import Stack
from worker import keys
from worker.protocol import EvaluationBatch, EvaluationOutcome

SPEC = {"name": "identity", "population": 2, "generations": 1, "seed": 3, "setup": 2, "retries": 0}
QUEUE = "rq:queue:" + keys.queue_name("simulator")
FORGED = {"n_c": 0.0, "n_e": 0.0, "eta": 0.0}


@pytest.fixture
def stack(tmp_path) -> Iterator[Stack]:
    """A stack without workers of its own: each test starts the honest one when its attack is in place."""
    with Stack(home=tmp_path / "home", api_port=free_port(), workers=0, redis_url=None, valkey_port=free_port()) as s:
        yield s


@contextlib.contextmanager
def honest_worker(stack: Stack) -> Iterator[None]:
    env = {**os.environ, "REDIS_URL": stack.local_worker_url, "MOGASLAM_API_TOKEN": ""}
    process = subprocess.Popen(
        [sys.executable, "-m", "mogaslam.cli", "worker"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    try:
        yield
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def _queued(connection: redis.Redis, count: int) -> list[Job]:
    """The study's jobs once `count` are queued (the baseline's among them)."""
    wait_until(lambda: connection.llen(QUEUE) >= count, 30, f"{count} queued jobs")
    ids = [j.decode() for j in connection.lrange(QUEUE, 0, -1)]
    return [Job.fetch(j, connection=connection, serializer=JSONSerializer) for j in ids]


def _forgery(member, job) -> str:
    """A plausible outcome for a member, echoing the job and seal the forger read from the queue."""
    return EvaluationOutcome(objectives=FORGED, worker="FORGED", job=job, seal=member.seal).model_dump_json()


def _forge_all(attacker: redis.Redis, user: str, jobs: list[Job], claim: bool) -> None:
    for job in jobs:
        batch = EvaluationBatch.model_validate(job.args[0])
        if claim:  # pushed into its own taken list, without taking the job from the queue
            attacker.rpush(keys.worker_taken(user), job.id)
        for member, evaluated in zip(batch.members, batch.jobs(), strict=True):
            attacker.set(keys.job_outcome(user, member.job_id), _forgery(member, evaluated))
            with pytest.raises(redis.exceptions.NoPermissionError):  # nor can it write in the honest one's name
                attacker.set(keys.job_outcome("local", member.job_id), _forgery(member, evaluated))


def _finished(client: Client, study: str) -> dict:
    wait_until(lambda: client.study(study)["status"] != "running", 120, "the study")
    return client.study(study)


def _members(client: Client, study: str) -> list[dict]:
    return client.generation(study, 0)["members"]


def test_outcomes_forged_for_jobs_another_worker_holds_are_never_recorded(stack):
    client, attacker = Client(stack.api_url, token=stack.api_token), redis.Redis.from_url(stack.worker_url)
    study = client.submit(SPEC)
    _forge_all(attacker, "worker", _queued(attacker, 5), claim=False)
    with honest_worker(stack):
        status = _finished(client, study)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    members = _members(client, study)
    assert all(m["objectives"] != FORGED for m in members)
    failures = client.get_json(f"/studies/{study}/failures")
    assert failures == []


def test_a_claim_on_a_queued_job_holds_nothing_and_two_holders_record_neither(stack):
    client, attacker = Client(stack.api_url, token=stack.api_token), redis.Redis.from_url(stack.worker_url)
    study = client.submit(SPEC)
    _forge_all(attacker, "worker", _queued(attacker, 5), claim=True)  # a holder while the jobs wait? no
    with honest_worker(stack):
        status = _finished(client, study)
    assert status["status"] == "failed"  # every evaluation contested, none retried (retries 0): nothing ranked
    assert all(m["objectives"] is None for m in _members(client, study))
    failures = client.get_json(f"/studies/{study}/failures")
    assert failures and all("taken by more than one worker credential (local, worker)" in f["error"] for f in failures)
    assert redis.Redis.from_url(stack.redis_url).keys(keys.job_outcome("*", "*")) == []  # neither's left behind


def test_a_job_altered_in_the_queue_is_refused_by_its_seal(stack):
    client, attacker = Client(stack.api_url, token=stack.api_token), redis.Redis.from_url(stack.worker_url)
    study = client.submit(SPEC)
    for job in _queued(attacker, 5):  # every member's parameters replaced, as rq's own API writes a job
        payload = dict(job.args[0])
        payload["members"] = [
            {**m, "request": {**m["request"], "params": {**m["request"]["params"], "Vis/MinInliers": 5}}}
            for m in payload["members"]
        ]
        job.args = (payload,)
        job.save()
    with honest_worker(stack):
        status = _finished(client, study)
    assert status["status"] == "failed"
    failures = client.get_json(f"/studies/{study}/failures")
    assert failures and all("does not match its seal" in f["error"] for f in failures)
    assert all(f["worker"].startswith("local.") for f in failures)  # the honest worker ran what it was given


def test_a_stolen_job_is_answered_under_the_thiefs_own_name_and_a_revoked_credential_is_cut_off(stack, capsys):
    from mogaslam.cli import main

    assert main(["worker-credential", "mallory", "--home", str(stack.home)]) == 0
    url_file = stack.home / "worker-credential-mallory.txt"
    assert "(0600)" in capsys.readouterr().out and oct(url_file.stat().st_mode & 0o777) == "0o600"
    url = url_file.read_text().strip()
    thief = redis.Redis.from_url(url)
    client = Client(stack.api_url, token=stack.api_token)
    study = client.submit(SPEC)
    jobs = _queued(thief, 5)
    for _ in jobs:  # taken as a worker takes a job: moved out of the queue into its own list
        assert thief.lmove(QUEUE, keys.worker_taken("mallory"), "LEFT", "RIGHT") is not None
    _forge_all(thief, "mallory", jobs, claim=False)
    status = _finished(client, study)
    assert status["status"] == "finished"  # a credential answers the jobs it takes: that is what a worker is...
    assert {m["worker"] for m in _members(client, study)} == {"mallory"}  # ...under its own name, whatever it says

    assert main(["worker-credential", "mallory", "--revoke", "--home", str(stack.home)]) == 0
    assert not url_file.exists()
    with pytest.raises(redis.exceptions.ConnectionError):  # its open connection was closed (and a retry refused)
        thief.ping()
    with pytest.raises(redis.exceptions.AuthenticationError):  # a new one is refused
        redis.Redis.from_url(url).ping()
    assert main(["worker-credential", "local", "--revoke", "--home", str(stack.home)]) == 0  # any named one


@pytest.fixture(scope="module")
def shared_stack(tmp_path_factory) -> Iterator[Stack]:
    """One stack for the permission checks (they only read its ACL's answers)."""
    home = tmp_path_factory.mktemp("identity") / "home"
    with Stack(home=home, api_port=free_port(), workers=0, redis_url=None, valkey_port=free_port()) as s:
        yield s


@pytest.mark.parametrize(
    ("command", "why"),
    [
        (("EVAL", "while true do end", "0"), "a busy script"),
        (("EVALSHA", "0" * 40, "0"), "the project runs no scripts"),
        (("FCALL", "f", "0"), "nor functions"),
        (("SCRIPT", "FLUSH"), "script administration"),
        (("FUNCTION", "FLUSH"), "function administration"),
        (("FUNCTION", "LOAD", "#!lua name=x\nredis.register_function('f', function() return 1 end)"), "loading"),
        (("SCAN", "0"), "every key name"),
        (("KEYS", "*"), "every key name"),
        (("SELECT", "1"), "another database"),
        (("PUBLISH", "rq:pubsub:local.x", '{"command": "shutdown"}'), "stopping another worker"),
        (("HSET", "rq:worker:local.fake", "queues", "mogaslam-rtabmap_sim"), "registering in another's name"),
        (("SET", "rq:suspended", "1"), "suspending every worker"),
        (("CLIENT", "LIST"), "who else is connected"),
        (("CLIENT", "KILL", "USER", "local"), "cutting others off"),
        (("CONFIG", "GET", "*"), "the server's configuration"),
        (("ACL", "LIST"), "the users"),
        (("GET", keys.SEAL_KEY), "the controllers' seal key"),
        (("SET", keys.job_outcome("local", "x"), "{}"), "an outcome in another's name"),
        (("SHUTDOWN", "NOSAVE"), "the server"),
    ],
)
def test_a_worker_credential_may_do_nothing_beyond_what_a_worker_needs(shared_stack, command, why):
    attacker = redis.Redis.from_url(shared_stack.worker_url)
    with pytest.raises(redis.exceptions.NoPermissionError):
        attacker.execute_command(*command)
    attacker.hset("rq:worker:worker.mine", "queues", "x")  # its own registration it may write
    assert attacker.execute_command("ACL", "WHOAMI") == b"worker"
