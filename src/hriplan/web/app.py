"""The FastAPI application: one router per area, shared state through ``Depends``.

=================  ==========================================================
router             area
=================  ==========================================================
``account``        first-run setup, sign-in, sign-out, health check
``sessions``       the console: patients, sessions, live view, controls, report
``tablet``         the patient tablet: pairing, page, WebSocket
``editor``         the task editor
``patients``       the patient record: history, score charts, comparison, notes
``admin``          users (roles, passwords, teams) and the audit log, for admins
``exports``        downloads: FHIR Bundle, item CSV, PDF report (access-checked)
=================  ==========================================================

``build_app`` opens storage and builds the ``WebState`` the routers depend on;
``lifespan`` does the start-up work (sessions a killed server left live are
marked interrupted) and the shutdown (live sessions end as interrupted).
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import Depends, FastAPI, HTTPException, Request
from fastapi.responses import JSONResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles
from fastapi.templating import Jinja2Templates

from hriplan.web import access, adapt, auth, exports, metrics, security
from hriplan.web.config import WebConfig
from hriplan.web.deps import PACKAGE_DIR, WebState, install_filters, require_clinician
from hriplan.web.live import SessionManager
from hriplan.web.routes import account, admin, editor, patients, sessions, tablet
from hriplan.web.storage import Store, recover_journals

log = logging.getLogger("hriplan.web")


def build_app(config: WebConfig) -> FastAPI:
    """Create the application; storage opens now (``hriplan serve`` and tests use it)."""
    # Patient codes and answers live here: readable by this user only.
    config.data_dir.mkdir(mode=0o700, parents=True, exist_ok=True)
    store = Store(config.database_url)
    state = WebState(
        config=config,
        store=store,
        manager=SessionManager(store, config),
        templates=install_filters(Jinja2Templates(directory=str(PACKAGE_DIR / "templates"))),
        sessions=auth.BrowserSessions(store, auth.CookieSigner(store.secret_key())),
        login_throttle=auth.LoginThrottle(),
        pairing_guard=auth.PairingGuard(
            per_client=config.pairing_failures_per_client,
            global_max=config.pairing_failures_global,
            window_s=config.pairing_window_s,
            lockout_s=config.pairing_lockout_s,
        ),
    )

    @asynccontextmanager
    async def lifespan(_app: FastAPI) -> AsyncIterator[None]:
        interrupted = store.mark_interrupted()
        if interrupted:
            log.warning("%d session(s) were interrupted by a server stop", len(interrupted))
            # What the killed server had only queued for the database: from the journals.
            recover_journals(store, config, interrupted)
            for session_id in interrupted:  # they ended too: into their patients' profiles
                await asyncio.to_thread(adapt.learn_quietly, state.manager, session_id)
        state.manager.metrics.loop.start()
        yield
        await state.manager.metrics.loop.stop()
        await state.manager.shutdown()
        store.close()

    app = FastAPI(title="hriplan", lifespan=lifespan, docs_url=None, redoc_url=None)
    app.state.web = state
    app.state.store = store
    app.state.manager = state.manager
    app.state.config = config
    app.state.issue_setup_token = lambda: account.issue_setup_token(state)
    metrics.install(app, state.manager.metrics, require_clinician)
    app.mount("/static", StaticFiles(directory=str(PACKAGE_DIR / "static")), name="static")
    for area in (account, sessions, patients, admin, tablet, editor):
        app.include_router(area.router)
    # Downloads of a patient's data: only the clinician's own patients, each one audited.
    app.include_router(exports.router, dependencies=[Depends(access.export_guard)])
    app.add_exception_handler(HTTPException, _http_error)  # type: ignore[arg-type]
    security.install(app, state)
    return app


async def _http_error(request: Request, error: HTTPException) -> Response:
    """Pages get a page (sign-in for a 401), the JSON API gets JSON."""
    wants_html = "text/html" in request.headers.get("accept", "")
    if error.status_code == 401 and wants_html and request.method == "GET":
        return RedirectResponse("/login", status_code=303)
    if wants_html and not request.url.path.startswith("/api/"):
        state: WebState = request.app.state.web
        return state.page(request, "base.html", status_code=error.status_code, error=error.detail)
    return JSONResponse({"detail": error.detail}, status_code=error.status_code)
