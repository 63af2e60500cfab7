"""Downloads of a session's or a patient's records: FHIR Bundle, item CSV, PDF report.

A self-contained ``APIRouter``; the application includes it with
``app.include_router(exports.router)``. It reads ``request.app.state.store`` (the web
``Store``) and needs a signed-in clinician (``request.state.browser``, set by the app's
session middleware). Access rules beyond "signed in" (which clinician may see which patient)
and audit records belong to the application: add them as router dependencies.

``session_record`` is also what ``hriplan export`` uses for web sessions.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Query, Request
from fastapi.responses import Response
from starlette.concurrency import run_in_threadpool

from hriplan.errors import HriplanError
from hriplan.records import fhir
from hriplan.records.reports import items_csv, report_pdf
from hriplan.records.session import SessionRecord, session_from_records
from hriplan.web.storage import Clinician, Store

JOURNAL_KINDS = ("session", "answer", "end")


def session_record(store: Store, session_id: str) -> SessionRecord:
    """A web session as the records package sees it (journal rows, task text, patient)."""
    view = store.session_view(session_id)
    row = store.session_row(session_id)
    if view is None or row is None:
        raise HriplanError(
            f"no web session {session_id!r}",
            hint="pass a .jsonl journal, or a session id of this web database",
        )
    journal = [entry.payload for entry in store.journal(session_id, JOURNAL_KINDS)]
    if not journal:
        raise HriplanError(f"web session {session_id!r} has no journal (it never started)")
    record = session_from_records(
        journal,
        task_text=row.task_yaml,
        task_name=row.task_name,
        patient_code=view.patient_code,
        source=f"web session {session_id}",
    )
    if row.status == "closed" and record.outcome == "interrupted":
        # closed as incomplete by the clinician: over, not in progress (FHIR "stopped")
        record = dataclasses.replace(record, outcome="closed")
    return record


def patient_records(store: Store, patient_code: str) -> list[SessionRecord]:
    """Every started web session of one patient, oldest first."""
    views = [v for v in store.sessions(limit=1_000_000) if v.patient_code == patient_code]
    records = []
    for view in sorted(views, key=lambda v: v.created_at):
        if store.journal(view.id, ("session",)):
            records.append(session_record(store, view.id))
    return records


def require_signed_in(request: Request) -> Clinician:
    """The signed-in clinician (401 otherwise)."""
    browser = getattr(request.state, "browser", None)
    uid = getattr(browser, "clinician_id", None)
    store: Store = request.app.state.store
    clinician = None if uid is None else store.clinician_by_id(uid)
    if clinician is None:
        raise HTTPException(status_code=401, detail="sign in first")
    return clinician


SignedIn = Annotated[Clinician, Depends(require_signed_in)]
router = APIRouter(tags=["exports"])


def _store(request: Request) -> Store:
    store: Store = request.app.state.store
    return store


def _load(loader: Callable[[], Any]) -> Any:
    try:
        return loader()
    except HriplanError as error:
        raise HTTPException(status_code=404, detail=error.message) from None


def _download(content: bytes | str, media_type: str, filename: str) -> Response:
    return Response(
        content=content,
        media_type=media_type,
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


def _bundle_response(records: list[SessionRecord], kind: str, filename: str) -> Response:
    try:
        bundle = fhir.patient_bundle(records, fhir.bundle_kind(kind))
    except ValueError as error:
        raise HTTPException(status_code=400, detail=str(error)) from None
    text = json.dumps(bundle, indent=2, ensure_ascii=False)
    return _download(text, "application/fhir+json", filename)


@router.get("/api/sessions/{session_id}/export/fhir")
def session_fhir(
    session_id: str,
    request: Request,
    clinician: SignedIn,
    bundle: Annotated[str, Query()] = "collection",
) -> Response:
    """The session's FHIR R4 Bundle (Patient, Questionnaire, response, score)."""
    record = _load(lambda: session_record(_store(request), session_id))
    return _bundle_response([record], bundle, f"session-{session_id}.fhir.json")


@router.get("/api/sessions/{session_id}/export/csv")
def session_csv(session_id: str, request: Request, clinician: SignedIn) -> Response:
    """The session's item-level results as CSV."""
    record = _load(lambda: session_record(_store(request), session_id))
    return _download(items_csv([record]), "text/csv; charset=utf-8", f"session-{session_id}.csv")


@router.get("/api/sessions/{session_id}/export/pdf")
async def session_pdf(session_id: str, request: Request, clinician: SignedIn) -> Response:
    """The session's PDF report (printed by Chromium, off the event loop)."""
    record = _load(lambda: session_record(_store(request), session_id))
    try:
        pdf = await run_in_threadpool(report_pdf, [record])
    except HriplanError as error:
        raise HTTPException(status_code=503, detail=error.message) from None
    return _download(pdf, "application/pdf", f"session-{session_id}.pdf")


def _patient(request: Request, code: str) -> list[SessionRecord]:
    records: list[SessionRecord] = _load(lambda: patient_records(_store(request), code))
    if not records:
        raise HTTPException(status_code=404, detail=f"no started session of patient {code!r}")
    return records


@router.get("/api/patients/{code}/export/fhir")
def patient_fhir(
    code: str,
    request: Request,
    clinician: SignedIn,
    bundle: Annotated[str, Query()] = "collection",
) -> Response:
    """Every session of the patient in one FHIR Bundle."""
    return _bundle_response(_patient(request, code), bundle, f"patient-{code}.fhir.json")


@router.get("/api/patients/{code}/export/csv")
def patient_csv(code: str, request: Request, clinician: SignedIn) -> Response:
    """Item-level results of every session of the patient."""
    return _download(
        items_csv(_patient(request, code)), "text/csv; charset=utf-8", f"patient-{code}.csv"
    )


@router.get("/api/patients/{code}/export/pdf")
async def patient_pdf(code: str, request: Request, clinician: SignedIn) -> Response:
    """The patient's PDF report: every session, oldest first."""
    records = _patient(request, code)
    try:
        pdf = await run_in_threadpool(report_pdf, records)
    except HriplanError as error:
        raise HTTPException(status_code=503, detail=error.message) from None
    return _download(pdf, "application/pdf", f"patient-{code}.pdf")
