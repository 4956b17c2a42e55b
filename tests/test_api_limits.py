"""Attacks on the API's request handling that must fail: oversized bodies are a 413 before anything reads them."""

from __future__ import annotations

import socket
from urllib.parse import urlparse

import httpx
from conftest import post

from api.http_protocol import MAX_HEADER_BYTES


def _raw_request(url: str, head: str) -> bytes:
    """Send only the request head (no body) and read the answer: proves the server answered unread."""
    where = urlparse(url)
    with socket.create_connection((where.hostname, where.port), timeout=30) as sock:
        sock.sendall(head.encode())
        answer = b""
        while b"\r\n\r\n" not in answer or not answer.rstrip().endswith(b"}"):
            chunk = sock.recv(65536)
            if not chunk:
                break
            answer += chunk
    return answer


def test_a_huge_declared_body_is_refused_before_it_is_sent(processes):
    _, url = processes.api()
    head = "POST /studies HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100000000\r\n\r\n"
    answer = _raw_request(url, head)
    assert answer.startswith(b"HTTP/1.1 413") and b"application/problem+json" in answer
    assert b"larger than 1000000 bytes" in answer
    assert httpx.get(f"{url}/healthz").status_code == 200


def test_a_chunked_body_is_refused_once_it_passes_the_cap(processes):
    _, url = processes.api()

    def chunks():
        yield b'{"name": "'
        for _ in range(40):
            yield b"x" * 65536  # 2.6 MB in all, no Content-Length
        yield b'"}'

    response = post(f"{url}/studies", content=chunks(), headers={"content-type": "application/json"})
    assert response.status_code == 413 and response.headers["content-type"].startswith("application/problem+json")
    assert response.json()["title"] == "Payload too large"
    small = post(f"{url}/studies", json={"name": "x" * 200, "population": 1})
    assert small.status_code == 422  # an ordinary body is still read and judged


def test_every_error_is_a_problem_and_the_schema_says_so(processes):
    _, url = processes.api()
    unknown = httpx.get(f"{url}/no/such/route")
    assert unknown.status_code == 404 and unknown.headers["content-type"].startswith("application/problem+json")
    wrong = httpx.put(f"{url}/studies")
    assert wrong.status_code == 405 and wrong.headers["content-type"].startswith("application/problem+json")
    assert wrong.headers["allow"] == "GET, POST"  # every method of the path, not just the first route's
    unparsable = post(f"{url}/studies", content=b"{not json", headers={"content-type": "application/json"})
    assert unparsable.status_code == 422 and unparsable.headers["content-type"].startswith("application/problem+json")
    for field, value in (("crossover_rate", False), ("population", True), ("population", "50"), ("seed", 1.5)):
        coerced = post(f"{url}/studies", json={"name": "x", field: value})
        assert coerced.status_code == 422 and coerced.json()["errors"][0]["field"] == field  # never coerced
    schema = httpx.get(f"{url}/openapi.json").json()
    assert "HTTPValidationError" not in schema["components"]["schemas"]
    for path, item in schema["paths"].items():
        for method, operation in item.items():
            responses = operation["responses"]
            assert {"500", "503"} <= set(responses), (method, path)
            for code, response in responses.items():
                if code[0] in "45":
                    assert list(response["content"]) == ["application/problem+json"], (method, path, code)
            if method == "get" or path == "/healthz":
                assert "security" not in operation  # reads are open by default: the schema says so
            else:
                assert operation["security"] == [{"HTTPBearer": []}] and "401" in responses
    assert schema["components"]["schemas"]["StudyCreate"]["properties"]["objectives"]["uniqueItems"] is True


def test_the_servers_own_400s_are_problems_and_a_huge_header_is_one_of_them(processes):
    _, url = processes.api()
    for head in (
        "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n",  # uvicorn answers this one itself
        "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + "a" * (2 * MAX_HEADER_BYTES) + "\r\n\r\n",
        "NOT A REQUEST\r\n\r\n",
    ):
        answer = _raw_request(url, head)
        assert answer.startswith(b"HTTP/1.1 400") and b"content-type: application/problem+json" in answer.lower()
        assert b'"status":400' in answer and b'"title":"Bad Request"' in answer
    fits = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\nX-Ok: " + "a" * 30_000 + "\r\n\r\n"
    assert _raw_request(url, fits).startswith(b"HTTP/1.1 200")  # a large but sane header is served
