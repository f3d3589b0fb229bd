"""The one rule for showing a storage URL: never with its password.

:func:`mask_url` is what every message, JSON field, table footer, report row and provenance record that
names a store goes through (``postgresql+psycopg://u:secretpw@host/db`` -> ``postgresql+psycopg://u:***@host/db``).
It masks every ``scheme://user:password@`` in a text, so a whole error line (a driver's message that
repeats the URL included) can be passed through it as well as a bare URL.
"""

from __future__ import annotations

import re

MASK = "***"

# scheme://user:password@ ; the password runs to the last '@' before the host (no whitespace, quote or '/')
_CREDENTIALS = re.compile(r"(?P<head>[A-Za-z][A-Za-z0-9+.\-]*://[^:/@\s'\"]*):(?P<password>[^\s'\"/]*)@")


def mask_url(text: object) -> str:
    """``text`` (a URL or a whole message) with the password of every URL in it replaced by ``***``."""
    return _CREDENTIALS.sub(lambda m: f"{m['head']}:{MASK}@", str(text))


def password_of(url: str) -> str | None:
    """The password a URL carries (None when it carries none): what a test greps every output for."""
    match = _CREDENTIALS.search(url)
    return match["password"] if match and match["password"] else None
