"""The clinician console and the patient tablet: a web app that runs real sessions.

Install with ``pip install 'hriplan[web]'`` and start it with ``hriplan serve``.
``create_app(WebConfig(...))`` builds the ASGI application; nothing here is imported
by the core package, so the CLI works without the web extra.
"""

from __future__ import annotations

__all__ = ["WebConfig", "create_app"]

from hriplan.web.config import WebConfig


def create_app(config: WebConfig) -> object:
    """Build the FastAPI application (imported lazily: it needs the ``web`` extra)."""
    from hriplan.web.app import build_app

    return build_app(config)
