"""The API's settings, from the environment (REDIS_URL, MOGASLAM_*), created once by whoever builds the app."""

from __future__ import annotations

from pydantic import AliasChoices, Field, SecretStr
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MOGASLAM_", extra="ignore")

    redis_url: str = Field(
        default="redis://127.0.0.1:6379/0", validation_alias=AliasChoices("REDIS_URL", "MOGASLAM_REDIS_URL")
    )
    api_token: SecretStr | None = None
    """MOGASLAM_API_TOKEN: the bearer token every change needs (none: the API accepts no change)."""
    auth_reads: bool = False
    """MOGASLAM_AUTH_READS: reads need the token too."""
    controller: bool = True
    """Run the study controller inside this API process (several processes may; leases share the studies)."""
    controller_interval_s: float = Field(default=1.0, gt=0, le=60)
    """MOGASLAM_CONTROLLER_INTERVAL_S: the longest the controller sleeps between two passes. Everything that moves a
    study wakes it at once (a batch's last outcome, a job failed as a whole, a new or cancelled study, a new
    validation), so this only paces what nothing announces: a worker lost without a word (≈ 8 s to notice
    anyway), a stalled study's next look. Each idle pass costs a few ms of CPU that the workers' cores pay."""
    lease_ttl_s: float = Field(default=10.0, gt=0.5, le=600)
    batch_target_s: float = Field(default=2.0, ge=0, le=3600)
    """MOGASLAM_BATCH_TARGET_S: the evaluation time one rq job aims to carry (api.batching): quick evaluations
    travel several to a job; 0 sends every candidate in a job of its own."""
    max_body_bytes: int = Field(default=1_000_000, ge=1_000, le=100_000_000)
    """Request bodies over this are a 413 before they are read (a study spec is a few kB)."""
    result_ttl_s: int = Field(default=86_400, ge=60)
    """How long rq keeps a finished job's result: only a buffer, the controller copies it at once."""
