"""Errors as RFC 9457 problem details, never a stack trace."""

from __future__ import annotations

import logging
import re

import redis
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from api.plain_errors import plain
from api.schemas import Problem
from slam_runner.maps.codec import MapRefused

log = logging.getLogger("mogaslam.api")
MEDIA_TYPE = "application/problem+json"


def problem(status: int, title: str, detail: str | None = None, errors: list | None = None) -> JSONResponse:
    body = Problem(title=title, status=status, detail=detail, errors=errors)
    return JSONResponse(body.model_dump(exclude_none=True), status_code=status, media_type=MEDIA_TYPE)


class FieldError(Exception):
    """A request that is well-formed but names something that does not exist (a 422 naming the field)."""

    status = 422
    title = "Invalid request"

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field, self.message = field, message


class StateConflict(FieldError):
    """A valid request the state of what it names cannot take — no live worker offers the runner, the generation
    has not finished (the same request may succeed later), the study tunes another package than the export format
    is for — a 409 naming the field."""

    status = 409
    title = "Conflict"


def install(app: FastAPI) -> None:
    @app.exception_handler(StarletteHTTPException)  # also Starlette's own: an unknown route (404), a wrong method (405)
    async def http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        response = problem(exc.status_code, _title(exc.status_code), str(exc.detail) if exc.detail else None)
        if exc.status_code == 401:
            response.headers["WWW-Authenticate"] = "Bearer"
        for name, value in (exc.headers or {}).items():
            response.headers[name] = value
        if exc.status_code == 405:  # Starlette lists only the first route's methods; a path may have several
            response.headers["Allow"] = ", ".join(_allowed_methods(app, request))
        return response

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = plain(exc.errors())
        detail = "; ".join(f"{e['field']}: {e['message']}" for e in errors)
        return problem(422, "Invalid request", detail, errors)

    @app.exception_handler(FieldError)
    async def field_error(_: Request, exc: FieldError) -> JSONResponse:
        errors = [{"field": exc.field, "message": exc.message}]
        return problem(exc.status, exc.title, f"{exc.field}: {exc.message}", errors)

    @app.exception_handler(MapRefused)  # a map stored before outcomes were checked (api.outcome_check)
    async def map_refused(_: Request, exc: MapRefused) -> JSONResponse:
        return problem(409, "Conflict", f"the stored map cannot be shown: {exc}")

    @app.exception_handler(redis.ConnectionError)
    @app.exception_handler(redis.TimeoutError)
    async def storage_down(_: Request, exc: redis.RedisError) -> JSONResponse:
        log.warning("redis unavailable: %s", exc)
        return problem(503, "Storage unavailable", "the Redis/Valkey server cannot be reached; retry shortly")

    @app.exception_handler(redis.ResponseError)
    async def storage_busy(request: Request, exc: redis.ResponseError) -> JSONResponse:
        if str(exc).startswith("BUSY"):  # a script runs (Valkey answers nothing else meanwhile)
            log.warning("redis busy: %s", exc)
            return problem(503, "Storage busy", "the Redis/Valkey server is busy (running a script); retry shortly")
        return await unexpected(request, exc)

    @app.exception_handler(Exception)
    async def unexpected(_: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error", exc_info=exc)
        return problem(500, "Internal error", "the error was logged on the server")


def _allowed_methods(app: FastAPI, request: Request) -> list[str]:
    """The methods the schema documents for the request's path (any of its routes)."""
    methods: set[str] = set()
    for template, item in app.openapi()["paths"].items():
        if re.fullmatch(re.sub(r"\{[^/]+\}", "[^/]+", template), request.url.path):
            methods |= {method.upper() for method in item}
    return sorted(methods)


def _title(status: int) -> str:
    titles = {
        400: "Bad request",
        405: "Method not allowed",
        401: "Unauthorized",
        404: "Not found",
        409: "Conflict",
        413: "Payload too large",
        422: "Invalid request",
    }
    return titles.get(status, "Error")


PROBLEM_RESPONSES: dict[int | str, dict] = {
    401: {"model": Problem, "description": "No or a wrong bearer token (changes always need one)"},
    404: {"model": Problem, "description": "No such study, generation or candidate"},
    409: {"model": Problem, "description": "Not possible yet in the study's state (e.g. nothing ranked to export)"},
    422: {"model": Problem, "description": "Invalid request: the fields at fault are named"},
    503: {"model": Problem, "description": "Redis/Valkey unreachable"},
}


ALWAYS: dict[str, str] = {
    "401": "No or a wrong bearer token (changes always need one; reads when MOGASLAM_AUTH_READS is set)",
    "500": "An unexpected error (logged on the server, never shown)",
    "503": "Redis/Valkey unreachable",
}
WITH_BODY: dict[str, str] = {
    "400": "The body could not be parsed",
    "413": "The request body is larger than the server's cap (1 MB by default)",
}
WITH_INPUT: dict[str, str] = {"422": "Invalid request: the fields at fault are named"}


def install_openapi(app: FastAPI, auth_reads: bool) -> None:
    """The schema says what the API does: every error is `application/problem+json` with the Problem schema
    (FastAPI would document `application/json` and HTTPValidationError), and every status any route can answer
    is documented on it (401, 500 and 503 everywhere; 400 and 413 with a body; 422 with any input). Reads are
    documented without the bearer requirement unless `auth_reads`; /healthz never has it."""

    def openapi() -> dict:
        if app.openapi_schema:
            return app.openapi_schema
        schema = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
        for path, item in schema["paths"].items():
            for method, operation in item.items():
                _document(path, method, operation, auth_reads)
        schemas = schema.setdefault("components", {}).setdefault("schemas", {})
        schemas.pop("HTTPValidationError", None)
        schemas.pop("ValidationError", None)
        schemas.setdefault("Problem", Problem.model_json_schema())
        app.openapi_schema = schema
        return schema

    app.openapi = openapi  # type: ignore[method-assign]


def _document(path: str, method: str, operation: dict, auth_reads: bool) -> None:
    """One operation's security and error responses, as the API really answers."""
    open_read = method in ("get", "head", "options") and not auth_reads
    if path == "/healthz" or open_read:
        operation.pop("security", None)
    responses = operation.setdefault("responses", {})
    extra = {**ALWAYS}
    if path == "/healthz" or open_read:
        extra.pop("401")
    if "requestBody" in operation:
        extra |= WITH_BODY | WITH_INPUT
    if operation.get("parameters"):
        extra |= WITH_INPUT
    for code, description in extra.items():
        responses.setdefault(code, {"description": description})
    for code, response in responses.items():
        if code[0] in "45":
            response["content"] = {MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}}
