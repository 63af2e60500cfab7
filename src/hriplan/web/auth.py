"""Clinician passwords (argon2), signed session cookies with a CSRF token,
one-time setup tokens and tablet pairing codes.

The browser cookie holds only a signed ``{"uid": ..., "csrf": ...}``; forms and
``fetch`` calls send the CSRF token back (field ``csrf_token`` or header
``X-CSRF-Token``) and every state-changing request is refused without it.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import time
from dataclasses import dataclass

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError
from itsdangerous import BadSignature, URLSafeTimedSerializer

SESSION_COOKIE = "hriplan_session"
TABLET_COOKIE = "hriplan_tablet"
SESSION_MAX_AGE_S = 12 * 3600
TABLET_MAX_AGE_S = 8 * 3600
MIN_PASSWORD_LENGTH = 8
# Pairing codes are read aloud / typed on a tablet: digits only, no ambiguity.
PAIRING_CODE_DIGITS = 6

_hasher = PasswordHasher()


def hash_password(password: str) -> str:
    return _hasher.hash(password)


def verify_password(password_hash: str, password: str) -> bool:
    try:
        return _hasher.verify(password_hash, password)
    except (VerificationError, InvalidHashError):
        return False


def needs_rehash(password_hash: str) -> bool:
    return _hasher.check_needs_rehash(password_hash)


def password_problem(password: str) -> str | None:
    """Why a new password is refused, or ``None`` if it is acceptable."""
    if len(password) < MIN_PASSWORD_LENGTH:
        return f"the password must have at least {MIN_PASSWORD_LENGTH} characters"
    return None


def token_digest(token: str) -> str:
    """What the database keeps of a bearer secret (pairing code, tablet token)."""
    return hashlib.sha256(token.encode()).hexdigest()


def new_pairing_code() -> str:
    return "".join(secrets.choice("0123456789") for _ in range(PAIRING_CODE_DIGITS))


def new_token() -> str:
    return secrets.token_urlsafe(32)


@dataclass(frozen=True, slots=True)
class BrowserSession:
    """What the signed cookie says about this browser."""

    csrf: str
    clinician_id: int | None = None


class CookieSigner:
    """Signs and reads the browser-session cookie."""

    def __init__(self, secret_key: str) -> None:
        self._serializer = URLSafeTimedSerializer(secret_key, salt="hriplan-session")

    def dump(self, session: BrowserSession) -> str:
        return self._serializer.dumps({"uid": session.clinician_id, "csrf": session.csrf})

    def load(self, cookie: str | None) -> BrowserSession | None:
        if not cookie:
            return None
        try:
            data = self._serializer.loads(cookie, max_age=SESSION_MAX_AGE_S)
        except BadSignature:
            return None
        if not isinstance(data, dict):
            return None
        csrf = data.get("csrf")
        uid = data.get("uid")
        if not isinstance(csrf, str) or not (uid is None or isinstance(uid, int)):
            return None
        return BrowserSession(csrf=csrf, clinician_id=uid)


def new_browser_session(clinician_id: int | None = None) -> BrowserSession:
    return BrowserSession(csrf=secrets.token_urlsafe(24), clinician_id=clinician_id)


def csrf_matches(expected: str, given: str | None) -> bool:
    return bool(given) and hmac.compare_digest(expected, given or "")


class LoginThrottle:
    """Refuses sign-in for a user name after repeated failures (slows password guessing)."""

    def __init__(self, max_failures: int = 5, window_s: float = 300.0, lockout_s: float = 60.0):
        self.max_failures = max_failures
        self.window_s = window_s
        self.lockout_s = lockout_s
        self._failures: dict[str, list[float]] = {}

    def _recent(self, username: str, now: float) -> list[float]:
        recent = [t for t in self._failures.get(username, []) if now - t < self.window_s]
        if recent:
            self._failures[username] = recent
        else:
            self._failures.pop(username, None)
        return recent

    def blocked(self, username: str, now: float | None = None) -> bool:
        now = time.monotonic() if now is None else now
        recent = self._recent(username, now)
        return len(recent) >= self.max_failures and now - recent[-1] < self.lockout_s

    def failed(self, username: str, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        self._recent(username, now)
        self._failures.setdefault(username, []).append(now)

    def succeeded(self, username: str) -> None:
        self._failures.pop(username, None)
