"""Who may control the robot: nobody needs a token on the loopback; off it, a token is required.

A token given on the command line is always required. Bound to any other address without
one, a random token is made (:func:`access_for`) and printed once by the command. Clients
send it as the header ``X-Attendant-Token``, as ``Authorization: Bearer TOKEN``, as the
query parameter ``token`` or, over the websocket, as the message's ``token`` field.
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets
from dataclasses import dataclass

LOOPBACK_NAMES = ("localhost",)
"""Host names taken as the loopback besides the loopback addresses."""


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is the local machine only."""
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class Access:
    """The control policy: ``token`` None means control is open (loopback only)."""

    token: str | None

    @property
    def required(self) -> bool:
        """Whether control actions need the token."""
        return self.token is not None

    def allows(self, given: str | None) -> bool:
        """Whether a request carrying ``given`` (None: no token) may control."""
        if self.token is None:
            return True
        return given is not None and hmac.compare_digest(given.encode(), self.token.encode())


def access_for(host: str, token: str | None) -> Access:
    """The policy for a server bound to ``host``: the given token, none on the loopback, else a new one."""
    if token is not None:
        if not token:
            raise ValueError("an empty token protects nothing")
        return Access(token)
    if is_loopback(host):
        return Access(None)
    return Access(secrets.token_urlsafe(18))


def bearer(header: str | None) -> str | None:
    """The token of an ``Authorization: Bearer TOKEN`` header (None without one)."""
    if header is None:
        return None
    scheme, _, value = header.partition(" ")
    return value.strip() or None if scheme.lower() == "bearer" else None
