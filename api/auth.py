"""Who may do what: a bearer token for every change (and, by a setting, for reads too).

Reads (GET) are open unless `MOGASLAM_AUTH_READS` is set; every other method needs
`Authorization: Bearer <MOGASLAM_API_TOKEN>`. An API started without a token accepts no change at all:
nothing is open by default. `/healthz` stays open (supervisors and load balancers probe it), and so do the
schema and docs (no data in them).
"""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import HTTPException, Request, Security
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

BEARER = HTTPBearer(auto_error=False, description="MOGASLAM_API_TOKEN (mogaslam up writes it to ~/.mogaslam/api-token)")
OPEN_PATHS = frozenset({"/healthz"})
READS = frozenset({"GET", "HEAD", "OPTIONS"})


Credentials = Annotated[HTTPAuthorizationCredentials | None, Security(BEARER)]


def authorize(request: Request, credentials: Credentials) -> None:
    """An app-wide dependency: raises 401 unless the request may proceed."""
    settings = request.app.state.settings
    if request.url.path in OPEN_PATHS or (request.method in READS and not settings.auth_reads):
        return
    expected = settings.api_token.get_secret_value().encode() if settings.api_token else b""
    if not expected:  # none, or an empty one: an empty token would let anybody in
        raise HTTPException(401, "this API has no token configured (MOGASLAM_API_TOKEN): it accepts no changes")
    given = credentials.credentials.encode() if credentials is not None else b""
    if not hmac.compare_digest(given, expected):
        raise HTTPException(401, "a valid bearer token is required (Authorization: Bearer <token>)")
