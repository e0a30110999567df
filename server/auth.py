"""Bearer tokens with two roles: `operator` may command the robot, `viewer` may only look.

Tokens live hashed in the store (`bartop token` makes them); BARTOP_TOKEN from the environment
is accepted as an operator token. Browsers log in once with `?token=` and then send an
HttpOnly, SameSite=Strict cookie.
"""

from __future__ import annotations

import hmac
import secrets
from dataclasses import dataclass
from typing import Annotated, Literal

from fastapi import Depends, HTTPException, Request, WebSocket, status

from .store import Store

Role = Literal["operator", "viewer"]
ROLES: tuple[Role, ...] = ("operator", "viewer")
COOKIE = "bartop_session"


@dataclass(frozen=True)
class Principal:
    role: Role


def new_token() -> str:
    return secrets.token_urlsafe(32)


class Authenticator:
    def __init__(self, store: Store, env_token: str | None = None) -> None:
        self._store = store
        self._env_token = env_token or None
        # Tokens are never revoked, so a role once found stays true: remembering it keeps
        # the store (and its lock, held through every fsync) off the request path. Unknown
        # tokens are looked up each time (`bartop token` may have added them since).
        self._known: dict[str, Role] = {}

    def role_of(self, token: str | None) -> Role | None:
        if not token:
            return None
        if self._env_token is not None and hmac.compare_digest(
            token.encode(), self._env_token.encode()
        ):
            return "operator"
        cached = self._known.get(token)
        if cached is not None:
            return cached
        role = self._store.token_role(token)
        for known in ROLES:
            if role == known:
                if len(self._known) < 10_000:  # tokens are few; never let the cache grow large
                    self._known[token] = known
                return known
        return None

    def issue(self, role: Role) -> str:
        token = new_token()
        self._store.add_token(token, role)
        return token


def request_token(conn: Request | WebSocket) -> str | None:
    """The bearer token from the Authorization header, else the login cookie."""
    header = conn.headers.get("authorization", "")
    if header.lower().startswith("bearer "):
        return header[7:].strip()
    return conn.cookies.get(COOKIE)


async def _principal(request: Request) -> Principal:
    auth: Authenticator = request.app.state.auth
    role = auth.role_of(request_token(request))
    if role is None:
        raise HTTPException(
            status.HTTP_401_UNAUTHORIZED,
            "missing or invalid token: send 'Authorization: Bearer <token>' or log in with ?token=",
            headers={"WWW-Authenticate": "Bearer"},
        )
    return Principal(role)


async def _operator(principal: Annotated[Principal, Depends(_principal)]) -> Principal:
    if principal.role != "operator":
        raise HTTPException(status.HTTP_403_FORBIDDEN, "this action needs an operator token")
    return principal


CurrentViewer = Annotated[Principal, Depends(_principal)]
CurrentOperator = Annotated[Principal, Depends(_operator)]
