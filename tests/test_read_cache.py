"""Reads that do not slow the study: finished generations from memory with ETags, progress without the state."""

from __future__ import annotations

import threading

import httpx
from conftest import AUTH, finish, wait_until
from test_service import spec, submit

from api.read_cache import GenerationCache
from worker import keys


def test_finished_generations_are_etagged_and_a_match_is_a_304(processes, clean_redis):
    _, url = processes.api()
    processes.workers(2, url)
    study = submit(url, spec(population=4, generations=3))
    wait_until(lambda: httpx.get(f"{url}/studies/{study}").json()["generations_done"] >= 1, 60, "generation 0")
    early = httpx.get(f"{url}/studies/{study}/generations")  # one, two or all three generations by now
    assert finish(url, study)["status"] == "finished"

    listed = httpx.get(f"{url}/studies/{study}/generations")
    assert len(listed.json()) == 3 and listed.json()[: len(early.json())] == early.json()  # finished is fixed
    assert (listed.headers["etag"] == early.headers["etag"]) == (len(early.json()) == 3)  # new generation, new tag
    for stale in (early.headers["etag"], '"not-a-tag-of-ours"'):
        response = httpx.get(f"{url}/studies/{study}/generations", headers={"If-None-Match": stale})
        assert response.status_code == (304 if stale == listed.headers["etag"] else 200)
    same = httpx.get(f"{url}/studies/{study}/generations", headers={"If-None-Match": listed.headers["etag"]})
    assert same.status_code == 304 and same.content == b""
    for header in (f'"x", W/{listed.headers["etag"]}', "*"):  # a list with a weak twin, and any tag at all
        assert httpx.get(f"{url}/studies/{study}/generations", headers={"If-None-Match": header}).status_code == 304

    for g in range(3):
        served = httpx.get(f"{url}/studies/{study}/generations/{g}")
        again = httpx.get(f"{url}/studies/{study}/generations/{g}", headers={"If-None-Match": served.headers["etag"]})
        assert (
            served.status_code == 200 and again.status_code == 304 and again.headers["etag"] == served.headers["etag"]
        )
    _, other = processes.api()  # another process builds the same bytes from Valkey: the cache changes nothing
    for g in range(3):
        assert (
            httpx.get(f"{other}/studies/{study}/generations/{g}").content
            == httpx.get(f"{url}/studies/{study}/generations/{g}").content
        )
    assert httpx.get(f"{url}/studies/{study}/generations/3").status_code == 404
    assert httpx.get(f"{url}/studies/{study}/generations/-1").status_code == 404

    assert httpx.delete(f"{url}/studies/{study}", headers=AUTH).status_code == 204
    for path in ("generations", "generations/0"):  # held in memory, but the study is gone
        assert httpx.get(f"{url}/studies/{study}/{path}").status_code == 404


def test_a_study_stored_without_progress_fields_still_reads(processes, clean_redis):
    _, url = processes.api()
    processes.workers(1, url)
    study = submit(url, spec(population=2, generations=2))
    assert finish(url, study)["status"] == "finished"
    before = httpx.get(f"{url}/studies/{study}").json()
    clean_redis.hdel(keys.study_meta(study), "progress_generation", "progress_evaluated", "progress_total")
    after = httpx.get(f"{url}/studies/{study}").json()
    assert (after["generation"], after["generation_progress"]) == (before["generation"], before["generation_progress"])
    assert httpx.get(f"{url}/studies").json()[0]["generation"] == before["generation"]


def test_a_generation_asked_for_by_many_at_once_is_built_once():
    """When a generation finishes every dashboard asks for it at the same moment: one request builds the body,
    the others wait for it (no timing: the first build is held open until all the others have asked)."""
    cache = GenerationCache()
    building, release, calls = threading.Event(), threading.Event(), []

    def build() -> bytes:
        calls.append(1)
        if len(calls) == 1:
            building.set()
            assert release.wait(30)
        return b'{"generation": 3}'

    first = threading.Thread(target=lambda: cache.body("s", 3, build))
    first.start()
    assert building.wait(30)
    bodies: list[bytes] = []
    ready = threading.Barrier(20 + 1)

    def ask() -> None:
        ready.wait(30)
        bodies.append(cache.body("s", 3, build))

    others = [threading.Thread(target=ask) for _ in range(20)]
    for thread in others:
        thread.start()
    ready.wait(30)  # every other request is under way while the first build is still open
    release.set()
    for thread in [first, *others]:
        thread.join(30)
    assert len(calls) == 1 and bodies == [b'{"generation": 3}'] * 20
