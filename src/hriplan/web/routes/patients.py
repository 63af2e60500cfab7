"""The patient record: every session and its result, score charts with the
interpretation bands, an item-by-item comparison of two sessions, clinicians' notes."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from hriplan.web import access, adapt, charts
from hriplan.web.deps import CSRF, ClinicianDep, StateDep, WebState
from hriplan.web.storage import Clinician, PatientView, SessionView, StorageError

router = APIRouter()


def _sessions(state: WebState, patient: PatientView) -> list[SessionView]:
    return state.store.sessions_of([patient.id], limit=10_000)


def _record(
    request: Request, state: WebState, clinician: Clinician, patient: PatientView,
    status_code: int = 200, **extra: Any,
) -> HTMLResponse:
    sessions = _sessions(state, patient)
    task_texts: dict[str, str] = {}
    task_langs: dict[str, str] = {}
    for view in sessions:  # newest first: the newest task file of each instrument
        if view.task_name not in task_texts:
            row = state.store.session_row(view.id)
            if row is not None:
                task_texts[view.task_name] = row.task_yaml
                task_langs[view.task_name] = row.language
    notes: dict[str, list[Any]] = {}
    for note in state.store.notes([v.id for v in sessions]):
        notes.setdefault(note.session_id, []).append(note)
    return state.page(
        request, "patient.html", status_code=status_code, clinician=clinician,
        patient=patient, sessions=sessions, notes=notes,
        charts=charts.score_charts(sessions, task_texts),
        completeness={v.id: state.manager.completeness(v.id)["state"] for v in sessions},
        users=state.store.clinicians() if clinician.is_admin else [],
        **_profile(state, patient, [(n, t, task_langs[n]) for n, t in task_texts.items()]),
        **extra,
    )


def _profile(
    state: WebState, patient: PatientView, tasks: list[tuple[str, str, str]]
) -> dict[str, Any]:
    """The patient's profile and what their next sessions would adapt, for the page."""
    try:
        profile = state.store.patient_profile(patient.id)
    except StorageError as error:
        return {"profile": None, "profile_error": str(error), "next_adaptations": []}
    if profile is None or profile.sessions == 0:
        return {"profile": None, "profile_error": None, "next_adaptations": []}
    return {
        "profile": adapt.profile_rows(profile),
        "profile_error": None,
        "next_adaptations": adapt.next_adaptations(state.manager, patient.id, tasks),
    }


@router.get("/patients/{code}", response_class=HTMLResponse)
def patient_page(
    request: Request, code: str, state: StateDep, clinician: ClinicianDep
) -> HTMLResponse:
    patient = access.patient_or_403(state.store, clinician, code, action="view",
                                    target="patient record")
    return _record(request, state, clinician, patient)


def _patient_session(state: WebState, patient: PatientView, session_id: str) -> SessionView:
    view = state.store.session_view(session_id)
    if view is None or view.patient_code != patient.code:
        raise HTTPException(status_code=404, detail=f"no session {session_id!r} of this patient")
    return view


@router.get("/patients/{code}/compare", response_class=HTMLResponse)
def compare_page(
    request: Request, code: str, state: StateDep, clinician: ClinicianDep,
    a: str = "", b: str = "",
) -> HTMLResponse:
    """Two sessions of one instrument, item by item: answers, points, what changed."""
    patient = access.patient_or_403(state.store, clinician, code, action="view",
                                    target=f"compare sessions {a} and {b}"[:200])
    first, second = _patient_session(state, patient, a), _patient_session(state, patient, b)
    if first.task_name != second.task_name:
        return _record(request, state, clinician, patient, status_code=400,
                       error="compare two sessions of the same instrument")
    older, newer = sorted((first, second), key=lambda v: v.created_at)
    items_old = {i["component"]: i for i in state.manager.result_items(older.id)}
    items_new = {i["component"]: i for i in state.manager.result_items(newer.id)}
    rows = []
    for title in [*items_old, *(t for t in items_new if t not in items_old)]:
        left, right = items_old.get(title), items_new.get(title)
        points_old = left["points"] if left else None
        points_new = right["points"] if right else None
        delta = None
        if isinstance(points_old, int | float) and isinstance(points_new, int | float):
            delta = points_new - points_old
        rows.append({
            "title": title,
            "old": left["value"] if left else None, "old_points": points_old,
            "new": right["value"] if right else None, "new_points": points_new,
            "delta": delta,
            "changed": (left or {}).get("value") != (right or {}).get("value"),
        })
    return state.page(request, "compare.html", clinician=clinician, patient=patient,
                      older=older, newer=newer, rows=rows)


@router.post("/sessions/{session_id}/notes", response_model=None, dependencies=CSRF)
async def add_note(
    request: Request, session_id: str, state: StateDep, clinician: ClinicianDep
) -> Response:
    patient = access.session_patient_or_403(state.store, clinician, session_id,
                                            action="change", target=f"note on {session_id}")
    form = await request.form()
    try:
        state.store.add_note(session_id, clinician.id, str(form.get("text", "")))
    except StorageError as error:
        return _record(request, state, clinician, patient, status_code=400, error=str(error))
    return RedirectResponse(_back(form.get("back"), patient, session_id), status_code=303)


@router.post("/notes/{note_id}", response_model=None, dependencies=CSRF)
async def edit_note(
    request: Request, note_id: int, state: StateDep, clinician: ClinicianDep
) -> Response:
    note = state.store.note(note_id)
    if note is None:
        raise HTTPException(status_code=404, detail="no such note")
    patient = access.session_patient_or_403(
        state.store, clinician, note.session_id, action="change", target=f"note {note_id}"
    )
    form = await request.form()
    try:
        state.store.update_note(note_id, clinician.id, str(form.get("text", "")))
    except StorageError as error:
        return _record(request, state, clinician, patient, status_code=400, error=str(error))
    return RedirectResponse(_back(form.get("back"), patient, note.session_id), status_code=303)


def _back(back: Any, patient: PatientView, session_id: str) -> str:
    """Where a note form returns: the session page or the record (never elsewhere)."""
    if back == "session":
        return f"/sessions/{session_id}#notes"
    return f"/patients/{patient.code}#s-{session_id}"


@router.post("/patients/{code}/assign", response_model=None, dependencies=CSRF)
async def assign_patient(
    request: Request, code: str, state: StateDep, clinician: ClinicianDep
) -> Response:
    """Admins give a patient to a clinician and/or a team."""
    access.require_admin(state.store, clinician, f"assign patient {code}")
    patient = access.patient_or_403(state.store, clinician, code, action="change",
                                    target="patient assignment", audit_ok=False)
    form = await request.form()
    owner, team = str(form.get("clinician_id", "")), str(form.get("team", "")).strip()
    try:
        state.store.assign_patient(code, int(owner) if owner.isdigit() else None, team or None)
    except StorageError as error:
        return _record(request, state, clinician, patient, status_code=400, error=str(error))
    state.store.audit(clinician=clinician, action="change", outcome="ok",
                      target="patient assignment", patient_code=code,
                      detail=f"clinician={owner or 'none'} team={team or 'none'}")
    return RedirectResponse(f"/patients/{code}", status_code=303)


@router.post("/patients/{code}/profile/reset", response_model=None, dependencies=CSRF)
async def reset_profile(
    request: Request, code: str, state: StateDep, clinician: ClinicianDep
) -> Response:
    """Forget what was learned about the patient's interaction (their scores stay)."""
    patient = access.patient_or_403(state.store, clinician, code, action="change",
                                    target="patient profile reset", audit_ok=False)
    try:
        forgotten = state.store.reset_profile(patient.id)
    except StorageError as error:
        return _record(request, state, clinician, patient, status_code=400, error=str(error))
    state.store.audit(clinician=clinician, action="change", outcome="ok",
                      target="patient profile reset", patient_code=code,
                      detail=f"forgot {forgotten} session(s)")
    return RedirectResponse(f"/patients/{code}#profile", status_code=303)
