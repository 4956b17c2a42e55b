"""Dependencies, declared once as Annotated aliases."""

from __future__ import annotations

from typing import Annotated

import redis
from fastapi import Depends, Request

from api.read_cache import GenerationCache
from api.settings import Settings
from api.store import StudyStore


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_redis(request: Request) -> redis.Redis:
    return request.app.state.redis


def get_store(request: Request) -> StudyStore:
    return StudyStore(request.app.state.redis)


def get_generation_cache(request: Request) -> GenerationCache:
    return request.app.state.generation_cache


SettingsDep = Annotated[Settings, Depends(get_settings)]
RedisDep = Annotated[redis.Redis, Depends(get_redis)]
StoreDep = Annotated[StudyStore, Depends(get_store)]
GenerationCacheDep = Annotated[GenerationCache, Depends(get_generation_cache)]
