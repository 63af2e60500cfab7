"""The clinician console: patients, sessions, their live view, controls and report."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request, WebSocket
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from pydantic import BaseModel, ValidationError
from starlette.concurrency import run_in_threadpool

from hriplan.errors import HriplanError
from hriplan.web import access, adapt, auth, catalog
from hriplan.web.deps import (
    CSRF,
    SUPPORTED_LANGUAGES,
    ClinicianDep,
    SocketStateDep,
    StateDep,
    WebState,
    refuse,
    same_origin,
)
from hriplan.web.live import LiveSession
from hriplan.web.storage import Clinician, SessionView, StorageError

router = APIRouter()


class InjectRequest(BaseModel):
    event: str


def _console(
    request: Request, state: WebState, clinician: Clinician, status_code: int = 200,
    patient_filter: str = "", **extra: Any,
) -> HTMLResponse:
    """The session list: only the patients this clinician may see (admins: all)."""
    store = state.store
    patients = store.visible_patients(clinician)
    chosen = [p for p in patients if p.code == patient_filter] if patient_filter else patients
    ids = None if clinician.is_admin and not patient_filter else [p.id for p in chosen]
    return state.page(
        request, "console.html", status_code=status_code, clinician=clinician,
        patients=[(p.id, p.code, p.created_at) for p in patients],
        profiles=store.profile_sessions([p.id for p in patients]),
        sessions=store.sessions_of(ids), patient_filter=patient_filter,
        tasks=catalog.available_tasks(store), **extra,
    )


def session_or_404(
    state: WebState, session_id: str, clinician: Clinician, action: str = "view",
    target: str | None = None, audit_ok: bool = True,
) -> SessionView:
    """The session, if it exists (404) and its patient is the clinician's (403, audited)."""
    view = state.store.session_view(session_id)
    if view is None:
        raise HTTPException(status_code=404, detail="no such session")
    access.session_patient_or_403(
        state.store, clinician, session_id, action=action,
        target=target or f"session {session_id}", audit_ok=audit_ok,
    )
    return view


def live_or_409(
    state: WebState, session_id: str, clinician: Clinician, target: str
) -> LiveSession:
    session_or_404(state, session_id, clinician, "change", target)
    live = state.manager.get(session_id)
    if live is None:
        raise HTTPException(status_code=409, detail="the session is not live any more")
    return live


@router.get("/console", response_class=HTMLResponse)
def console(
    request: Request, state: StateDep, clinician: ClinicianDep, patient: str = ""
) -> HTMLResponse:
    if patient:
        access.patient_or_403(state.store, clinician, patient, action="view",
                              target="console session list")
    return _console(request, state, clinician, patient_filter=patient)


@router.post("/patients", response_model=None, dependencies=CSRF)
async def add_patient(request: Request, state: StateDep, clinician: ClinicianDep) -> Response:
    form = await request.form()
    try:
        code = str(form.get("code", "")).strip()
        state.store.add_patient(code, clinician.id, clinician.team)
    except StorageError as error:
        return _console(request, state, clinician, status_code=400, error=str(error))
    state.store.audit(clinician=clinician, action="change", outcome="ok",
                      target="patient registered", patient_code=code)
    return RedirectResponse("/console", status_code=303)


@router.post("/sessions", response_model=None, dependencies=CSRF)
async def create_session(request: Request, state: StateDep, clinician: ClinicianDep) -> Response:
    form = await request.form()
    code, task_name, lang = (str(form.get(k, "")) for k in ("patient_code", "task", "lang"))
    store = state.store
    try:
        patient_id = store.patient_id(code)
        if patient_id is None:
            raise StorageError(f"unknown patient code {code!r}", hint="register it first")
        access.patient_or_403(store, clinician, code, action="change",
                              target=f"new {task_name} session")
        if lang not in SUPPORTED_LANGUAGES:
            raise StorageError(f"unsupported language {lang!r}", hint="use en or es")
        task_text = catalog.task_text(store, task_name)
        await run_in_threadpool(catalog.require_playable, task_text, lang)
        # The switch is on unless the form shows it unticked ("Adapt to this patient").
        requested = form.get("adapt") == "on" or "adapt_shown" not in form
        adaptation = await run_in_threadpool(
            adapt.for_new_session, state.manager, patient_id=patient_id,
            task_name=task_name, task_yaml=task_text, lang=lang, requested=requested,
        )
        live = state.manager.create(
            patient_id=patient_id,
            clinician_id=clinician.id,
            task_name=task_name,
            task_yaml=task_text,
            language=lang,
            adaptation=adaptation,
        )
    except HriplanError as error:
        return _console(request, state, clinician, status_code=400, error=str(error))
    return RedirectResponse(f"/sessions/{live.session_id}", status_code=303)


@router.get("/sessions/{session_id}", response_class=HTMLResponse)
def session_page(
    request: Request, session_id: str, state: StateDep, clinician: ClinicianDep
) -> HTMLResponse:
    view = session_or_404(state, session_id, clinician)
    live = state.manager.get(session_id)
    return state.page(
        request,
        "session.html",
        clinician=clinician,
        s=view,
        live=live is not None,
        pairing_code=live.pairing_code if live else None,
        result=view.result,
        items=state.manager.result_items(session_id),
        completeness=state.manager.completeness(session_id),
        heartbeat_s=state.config.heartbeat_s,
        notes=state.store.notes([session_id]),
    )


@router.post("/sessions/{session_id}/resume", response_model=None, dependencies=CSRF)
async def resume_interrupted(
    session_id: str, state: StateDep, clinician: ClinicianDep
) -> Response:
    """Resume an interrupted session: the same session, its answers kept, a new pairing
    code; the rest is asked once the tablet is paired and the clinician starts it."""
    session_or_404(state, session_id, clinician, "change", f"session {session_id} resume",
                   audit_ok=False)
    try:
        live = await state.manager.resume_interrupted(session_id)
    except HriplanError as error:
        raise HTTPException(status_code=409, detail=f"cannot resume: {error}") from None
    assert live.resumption is not None
    point = live.resumption.point
    state.store.audit(
        clinician=clinician, action="change", outcome="ok",
        target=f"session {session_id} resumed", patient_code=_patient_code(state, session_id),
        detail=f"{point.answers} answer(s) kept",
    )
    return RedirectResponse(f"/sessions/{session_id}", status_code=303)


@router.post("/sessions/{session_id}/close", response_model=None, dependencies=CSRF)
async def close_interrupted(
    session_id: str, state: StateDep, clinician: ClinicianDep
) -> Response:
    """Close an interrupted session as incomplete, with its partial score."""
    session_or_404(state, session_id, clinician, "change", f"session {session_id} close",
                   audit_ok=False)
    try:
        result = await state.manager.close_interrupted(session_id, clinician.username)
    except HriplanError as error:
        raise HTTPException(status_code=409, detail=f"cannot close: {error}") from None
    state.store.audit(
        clinician=clinician, action="change", outcome="ok",
        target=f"session {session_id} closed as incomplete",
        patient_code=_patient_code(state, session_id),
        detail=f"partial total {result.get('total')}",
    )
    return RedirectResponse(f"/sessions/{session_id}", status_code=303)


def _patient_code(state: WebState, session_id: str) -> str | None:
    patient = state.store.session_patient(session_id)
    return patient.code if patient else None


@router.get("/sessions/{session_id}/report", response_class=HTMLResponse)
def report_page(
    request: Request, session_id: str, state: StateDep, clinician: ClinicianDep
) -> HTMLResponse:
    view = session_or_404(state, session_id, clinician, target=f"session {session_id} report")
    return state.page(
        request,
        "report.html",
        clinician=clinician,
        s=view,
        result=view.result,
        items=state.manager.result_items(session_id),
        completeness=state.manager.completeness(session_id),
        task_title=catalog.task_title(state.store, view.task_name, view.language),
    )


@router.get("/api/sessions/{session_id}")
def session_state(session_id: str, state: StateDep, clinician: ClinicianDep) -> dict[str, Any]:
    # Refusals are audited; allowed reads of the live state are not (the page was).
    session_or_404(state, session_id, clinician, target=f"session {session_id} state",
                   audit_ok=False)
    return state.manager.snapshot(session_id)


@router.post("/api/sessions/{session_id}/{action}", dependencies=CSRF)
async def session_action(
    request: Request, session_id: str, action: str, state: StateDep, clinician: ClinicianDep
) -> dict[str, Any]:
    live = live_or_409(state, session_id, clinician, f"session {session_id} {action}"[:200])
    try:
        if action == "start":
            await live.start()
        elif action == "pause":
            await live.pause()
        elif action == "resume":
            await live.resume()
        elif action == "stop":
            await live.stop("stopped by the clinician")
        elif action == "inject":
            try:
                body = InjectRequest.model_validate(await request.json())
            except (ValueError, ValidationError):
                detail = 'expected {"event": NAME}'
                raise HTTPException(status_code=400, detail=detail) from None
            await live.inject(body.event)
        elif action == "pairing":
            return {"pairing_code": state.manager.renew_pairing(live)}
        else:
            raise HTTPException(status_code=404, detail=f"unknown action {action!r}")
    except HriplanError as error:
        raise HTTPException(status_code=409, detail=str(error)) from None
    return {"status": live.status}


@router.websocket("/ws/console/{session_id}")
async def console_socket(websocket: WebSocket, session_id: str, state: SocketStateDep) -> None:
    if not same_origin(websocket.headers.get("origin"), websocket.headers.get("host")):
        await refuse(websocket, 4403)
        return
    browser = state.sessions.load(websocket.cookies.get(auth.SESSION_COOKIE))
    clinician = None
    if browser is not None and browser.clinician_id is not None:
        clinician = state.store.clinician_by_id(browser.clinician_id)
    if clinician is None or not clinician.active:
        await refuse(websocket, 4401)
        return
    patient = state.store.session_patient(session_id)
    if patient is None:
        await refuse(websocket, 4404)
        return
    if not access.can_see(clinician, patient):
        state.store.audit(clinician=clinician, action="view", outcome="refused",
                          target=f"session {session_id} live view", patient_code=patient.code,
                          detail="not this clinician's patient")
        await refuse(websocket, 4403)
        return
    await websocket.accept()
    await state.manager.watch(session_id, websocket)
