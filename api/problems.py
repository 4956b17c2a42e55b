"""Errors as RFC 9457 problem details, never a stack trace."""

from __future__ import annotations

import logging

import redis
from fastapi import FastAPI, HTTPException, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from api.schemas import Problem

log = logging.getLogger("mogaslam.api")
MEDIA_TYPE = "application/problem+json"


def problem(status: int, title: str, detail: str | None = None, errors: list | None = None) -> JSONResponse:
    body = Problem(title=title, status=status, detail=detail, errors=errors)
    return JSONResponse(body.model_dump(exclude_none=True), status_code=status, media_type=MEDIA_TYPE)


class FieldError(Exception):
    """A request that is well-formed but names something that does not exist (a 422 naming the field)."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field, self.message = field, message


def _field(loc: tuple) -> str:
    parts = [str(p) for p in loc if p not in ("body", "query", "path")]
    return ".".join(parts) or "body"


def install(app: FastAPI) -> None:
    @app.exception_handler(HTTPException)
    async def http_error(_: Request, exc: HTTPException) -> JSONResponse:
        response = problem(exc.status_code, _title(exc.status_code), str(exc.detail) if exc.detail else None)
        if exc.status_code == 401:
            response.headers["WWW-Authenticate"] = "Bearer"
        return response

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = [{"field": _field(tuple(e["loc"])), "message": e["msg"]} for e in exc.errors()]
        detail = "; ".join(f"{e['field']}: {e['message']}" for e in errors)
        return problem(422, "Invalid request", detail, errors)

    @app.exception_handler(FieldError)
    async def field_error(_: Request, exc: FieldError) -> JSONResponse:
        return problem(
            422, "Invalid request", f"{exc.field}: {exc.message}", [{"field": exc.field, "message": exc.message}]
        )

    @app.exception_handler(redis.ConnectionError)
    async def storage_down(_: Request, exc: redis.ConnectionError) -> JSONResponse:
        log.warning("redis unavailable: %s", exc)
        return problem(503, "Storage unavailable", "the Redis/Valkey server cannot be reached; retry shortly")

    @app.exception_handler(Exception)
    async def unexpected(_: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error", exc_info=exc)
        return problem(500, "Internal error", "the error was logged on the server")


def _title(status: int) -> str:
    titles = {
        400: "Bad request",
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
