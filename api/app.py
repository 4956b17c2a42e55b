"""The FastAPI application: routers, problem details, and the study controller in its lifespan."""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import redis
from fastapi import Depends, FastAPI

from api import problems
from api.auth import authorize
from api.body_limit import BodyLimit
from api.controller import Controller
from api.read_cache import GenerationCache
from api.routers import dashboard, docs, exports, health, reports, studies, validations, verifications, workers
from api.settings import Settings


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        connection = redis.Redis.from_url(settings.redis_url)
        app.state.settings, app.state.redis = settings, connection
        app.state.generation_cache = GenerationCache()
        controller = Controller(connection, settings) if settings.controller else None
        if controller:
            controller.start()
        try:
            yield
        finally:
            if controller:
                controller.stop()
                controller.release_leases()
            connection.close()

    app = FastAPI(
        title="mogaslam",
        version="0.1.0",
        lifespan=lifespan,
        description="Multi-objective genetic tuning of SLAM parameters: POST a study, workers evaluate it. "
        "Changes need `Authorization: Bearer <MOGASLAM_API_TOKEN>`; reads too when MOGASLAM_AUTH_READS is set.",
        dependencies=[Depends(authorize)],
        docs_url=None,  # served offline by api.routers.docs
        redoc_url=None,
    )
    problems.install(app)
    problems.install_openapi(app, settings.auth_reads)
    app.add_middleware(BodyLimit, max_bytes=settings.max_body_bytes)
    routers = (studies, reports, exports, validations, verifications, workers, health, dashboard, docs)
    for module in routers:
        app.include_router(module.router)
    return app


def main() -> FastAPI:
    """uvicorn factory: `uvicorn --factory api.app:main`."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    return create_app()
