"""Resume and close-as-incomplete of interrupted web sessions over HTTP, in process: the
refusals (not interrupted, no journal, a journal that does not replay, another clinician's
patient), closing with the partial score, and a session stopped while paused resumed to its
end. The SIGKILL path against a real ``hriplan serve`` is ``test_resume_server``."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest

httpx = pytest.importorskip("httpx")
pytest.importorskip("websockets.sync.client")
pytest.importorskip("fastapi")

from hriplan.web import auth  # noqa: E402

from . import pg  # noqa: E402
from .conftest import FAST, RunningServer, option_questions, start_server  # noqa: E402
from .tablet_player import PairedSession, Player, csrf_of, paired_session, signed_in  # noqa: E402

TASK = option_questions("Five questions", 5, titled=True, bands=[(0, 2, "Low"), (3, 5, "High")])
OTHER = ("dr-stranger", "the stranger's password")
NAMES = ("resumed", "closed", "no-journal", "tampered", "stranger")


def _paused_after_two(server: RunningServer, patient: str) -> str:
    """A session with two answers, paused while the third question is open."""
    session: PairedSession = paired_session(server, patient, TASK, "five")
    with session.connect() as socket:
        player = Player(socket)
        session.start()
        while True:
            message = json.loads(socket.recv(timeout=30))
            if message.get("type") == "listen" and len(player.answers) >= 2:
                break
            player._handle_decoded(message)
        paused = session.client.post(
            f"/api/sessions/{session.session_id}/pause",
            headers={"x-csrf-token": session.csrf},
            json={},
        )
        assert paused.status_code == 200, paused.text
    return session.session_id


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """Five sessions interrupted by a server stop (two answers each), and the server again."""
    folder = tmp_path_factory.mktemp("resume")
    url = pg.database_url(pg.WEB_SUITE_DB, folder / "db")
    first = start_server(folder / "data", db_url=url, **FAST)
    try:
        ids = {name: _paused_after_two(first, f"P-{name.upper()}") for name in NAMES}
    finally:
        first.stop()  # live sessions end as interrupted, their answers stored
    server = start_server(folder / "data", db_url=url, **FAST)
    try:
        server.store.add_clinician(OTHER[0], auth.hash_password(OTHER[1]), is_admin=False)
        yield {"server": server, "ids": ids}
    finally:
        server.stop()


def _post(server: RunningServer, client: Any, token: str, path: str) -> Any:
    return client.post(path, data={"csrf_token": token}, headers={"accept": "text/html"})


def test_an_interrupted_session_offers_resume_and_close(interrupted: dict[str, Any]) -> None:
    server: RunningServer = interrupted["server"]
    client, _token = signed_in(server)
    session_id = interrupted["ids"]["closed"]
    assert server.store.session_view(session_id).status == "interrupted"
    page = client.get(f"/sessions/{session_id}").text
    assert 'id="btn-resume-interrupted"' in page and 'id="btn-close-incomplete"' in page
    finished = paired_session(server, "P-DONE", TASK, "five")
    with finished.connect() as socket:
        finished.start()
        Player(socket).play_to_end()
    assert finished.wait_final() == "finished"
    page = client.get(f"/sessions/{finished.session_id}").text
    assert "btn-resume-interrupted" not in page
    refused = client.post(f"/sessions/{finished.session_id}/resume", data={"csrf_token": _token})
    assert refused.status_code == 409
    assert "only an interrupted session can be resumed" in refused.json()["detail"]
    # Killed after the end record but before the status was stored: nothing to resume.
    server.store.set_status(finished.session_id, "interrupted")
    refused = client.post(f"/sessions/{finished.session_id}/resume", data={"csrf_token": _token})
    assert refused.status_code == 409
    assert "the session is complete: there is nothing to resume" in refused.json()["detail"]
    assert server.store.session_view(finished.session_id).status == "interrupted"


def test_closing_as_incomplete_keeps_the_partial_score_and_a_provisional_band(
    interrupted: dict[str, Any],
) -> None:
    server: RunningServer = interrupted["server"]
    client, token = signed_in(server)
    session_id = interrupted["ids"]["closed"]
    closed = client.post(f"/sessions/{session_id}/close", data={"csrf_token": token})
    assert closed.status_code == 303, closed.text
    view = server.store.session_view(session_id)
    assert view.status == "closed"
    assert view.result["total"] == 2 and view.result["complete"] is False
    assert view.result["band"] is None and view.result["provisional_band"] == "Low"
    assert view.result["missing"] == ["q3", "q4", "q5"]
    page = client.get(f"/sessions/{session_id}").text
    assert 'id="score-provisional"' in page and "Provisional only, not a result: Low" in page
    assert "Item 3, Item 4, Item 5" in page  # the missing items by title
    assert "btn-resume-interrupted" not in page
    again = client.post(f"/sessions/{session_id}/resume", data={"csrf_token": token})
    assert again.status_code == 409 and "the session is closed" in again.json()["detail"]
    audit = [(e.target, e.outcome) for e in server.store.audit_entries(patient_code="P-CLOSED")]
    assert (f"session {session_id} closed as incomplete", "ok") in audit
    bundle = client.get(f"/api/sessions/{session_id}/export/fhir").json()
    responses = [
        e["resource"]
        for e in bundle["entry"]
        if e["resource"]["resourceType"] == "QuestionnaireResponse"
    ]
    assert [r["status"] for r in responses] == ["stopped"]  # over, not "in-progress"


def test_resume_refuses_a_missing_journal_and_one_that_does_not_replay(
    interrupted: dict[str, Any],
) -> None:
    server: RunningServer = interrupted["server"]
    client, token = signed_in(server)
    journals = server.config.journal_dir
    missing = interrupted["ids"]["no-journal"]
    (journals / f"{missing}.jsonl").unlink()
    refused = _post(server, client, token, f"/sessions/{missing}/resume")
    assert refused.status_code == 409  # an error page naming the cause
    assert "the session&#39;s journal is missing" in refused.text
    tampered = interrupted["ids"]["tampered"]
    path = journals / f"{tampered}.jsonl"
    records = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]
    for record in records:  # as if the task had asked something else
        for command in record.get("commands") or ():
            if command.get("text"):
                command["text"] = "A question the task does not have?"
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    refused = client.post(f"/sessions/{tampered}/resume", data={"csrf_token": token})
    assert refused.status_code == 409
    assert "the journal does not replay" in refused.json()["detail"]
    for session_id in (missing, tampered):  # refused: still interrupted, nothing reopened
        assert server.store.session_view(session_id).status == "interrupted"
        assert server.app.state.manager.get(session_id) is None


def test_another_clinicians_patient_is_neither_resumed_nor_closed(
    interrupted: dict[str, Any],
) -> None:
    server: RunningServer = interrupted["server"]
    session_id = interrupted["ids"]["stranger"]
    client = httpx.Client(base_url=server.base_url, follow_redirects=False, timeout=30)
    token = csrf_of(client.get("/login").text)
    client.post("/login", data={"username": OTHER[0], "password": OTHER[1], "csrf_token": token})
    token = csrf_of(client.get("/account").text)
    for action in ("resume", "close"):
        refused = client.post(f"/sessions/{session_id}/{action}", data={"csrf_token": token})
        assert refused.status_code == 403
    assert server.store.session_view(session_id).status == "interrupted"
    refusals = server.store.audit_entries(patient_code="P-STRANGER", outcome="refused")
    assert {e.target for e in refusals} >= {
        f"session {session_id} resume",
        f"session {session_id} close",
    }


def test_a_session_interrupted_while_paused_resumes_on_hold_and_finishes(
    interrupted: dict[str, Any],
) -> None:
    from hriplan.execution.replay import replay_journal

    server: RunningServer = interrupted["server"]
    client, token = signed_in(server)
    session_id = interrupted["ids"]["resumed"]
    kept = [(a.component, a.value) for a in server.store.answers(session_id)]
    assert kept == [("q1", "yes"), ("q2", "yes")]
    resumed = client.post(f"/sessions/{session_id}/resume", data={"csrf_token": token})
    assert resumed.status_code == 303, resumed.text
    live = server.app.state.manager.get(session_id)
    assert live is not None and live.pairing_code
    tablet = httpx.Client(base_url=server.base_url, follow_redirects=False, timeout=30)
    paired = tablet.post(
        "/tablet/pair",
        data={"code": live.pairing_code, "csrf_token": csrf_of(tablet.get("/tablet").text)},
    )
    assert paired.status_code == 303
    session = PairedSession(
        server, client, token, session_id, "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())
    )
    with session.connect() as socket:
        player = Player(socket)
        player.step()  # the restore: nothing on screen yet
        session.start()
        assert session.status() == "paused"  # it was paused when the server stopped
        go_on = client.post(
            f"/api/sessions/{session_id}/resume", headers={"x-csrf-token": token}, json={}
        )
        assert go_on.status_code == 200, go_on.text
        player.play_to_end()
    assert session.wait_final() == "finished"
    answers = [(a.component, a.value) for a in server.store.answers(session_id)]
    assert answers == [*kept, ("q3", "yes"), ("q4", "yes"), ("q5", "yes")]
    view = server.store.session_view(session_id)
    assert view.result["complete"] is True and view.result["total"] == 5
    assert view.result["band"] == "High"
    report = replay_journal(server.config.journal_dir / f"{session_id}.jsonl")
    assert report.ok and report.ended, report.summary()
    page = client.get(f"/sessions/{session_id}").text
    assert "btn-resume-interrupted" not in page
