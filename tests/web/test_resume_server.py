"""A web session killed after 4 answers resumes and finishes with those 4 answers and the
rest asked (issue 14's bar), against a real ``hriplan serve`` process: the tablet is played
over its WebSocket protocol, the server is SIGKILLed, started again, and the console's
Resume is posted over HTTP. SQLite by default; PostgreSQL with ``HRIPLAN_TEST_DB``."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

httpx = pytest.importorskip("httpx")
ws_client = pytest.importorskip("websockets.sync.client")
pytest.importorskip("fastapi")

from . import pg  # noqa: E402
from .conftest import free_port, option_questions, serve_process  # noqa: E402
from .tablet_player import Player, csrf_of  # noqa: E402

USER, PASSWORD = "dr-resume", "resume test password"
PATIENT = "PX-RESUME"
ITEMS = 7
QUESTIONS = option_questions(
    "Seven questions", ITEMS, titled=True, bands=[(0, 3, "Low"), (4, 7, "High")]
)
#: The answers in the order the items are asked: four before the kill, three after.
BEFORE = ["yes", "no", "yes", "yes"]
AFTER = ["no", "yes", "yes"]


class Scheduled(Player):
    """Answers from a list, and notes which act each question was for."""

    def __init__(self, socket: Any, values: list[str]) -> None:
        super().__init__(socket)
        self.values = values
        self.listens: list[str] = []

    def reply_for(self, command: dict[str, Any]) -> dict[str, Any]:
        if command["type"] == "listen":
            self.listens.append(str(command["act_id"]))
            return {
                "type": "answer",
                "command_id": command["id"],
                "value": self.values[len(self.answers)],
                "channel": "touch",
            }
        return super().reply_for(command)


def _serve(data_dir: Path, db_url: str, port: int, log: Path) -> subprocess.Popen[bytes]:
    return serve_process(data_dir, port, log, "--db", db_url, "--listen-timeout", "20")


def _console(base: str) -> tuple[Any, str]:
    client = httpx.Client(base_url=base, follow_redirects=False, timeout=60)
    token = csrf_of(client.get("/login").text)
    signed = client.post(
        "/login", data={"username": USER, "password": PASSWORD, "csrf_token": token}
    )
    assert signed.status_code == 303, signed.text
    return client, csrf_of(client.get("/console").text)


def _pair(base: str, code: str) -> str:
    """Pair a tablet with ``code`` as the tablet page does; its cookie."""
    tablet = httpx.Client(base_url=base, follow_redirects=False, timeout=30)
    paired = tablet.post(
        "/tablet/pair", data={"code": code, "csrf_token": csrf_of(tablet.get("/tablet").text)}
    )
    assert paired.status_code == 303, paired.text
    return "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())


def _start(client: Any, token: str, session_id: str) -> None:
    """Press Start once the tablet's connection has reached the server."""
    deadline = time.monotonic() + 30
    while (
        client.post(
            f"/api/sessions/{session_id}/start", headers={"x-csrf-token": token}, json={}
        ).status_code
        != 200
    ):
        assert time.monotonic() < deadline, "the session did not start"
        time.sleep(0.1)


def _wait_final(client: Any, session_id: str) -> dict[str, Any]:
    deadline = time.monotonic() + 60
    while True:
        state: dict[str, Any] = client.get(f"/api/sessions/{session_id}").json()
        if state["status"] not in ("waiting", "running", "paused"):
            return state
        assert time.monotonic() < deadline, f"the session is still {state['status']}"
        time.sleep(0.1)


def test_a_web_session_killed_after_four_answers_resumes_and_finishes(tmp_path: Path) -> None:
    from hriplan.execution.journal import read_journal
    from hriplan.execution.replay import replay_journal
    from hriplan.web import auth
    from hriplan.web.storage import Store

    db_url = pg.database_url(pg.WEB_SUITE_DB, tmp_path / "db")
    store = Store(db_url)
    store.add_clinician(USER, auth.hash_password(PASSWORD), is_admin=True)
    store.close()
    data_dir, log, port = tmp_path / "data", tmp_path / "server.log", free_port()
    base = f"http://127.0.0.1:{port}"
    ws_url = base.replace("http://", "ws://") + "/ws/tablet"

    # 1. A session on the console, a tablet answering four items, then a SIGKILL the
    #    instant the server sends the next command (the fourth answer is acknowledged).
    process = _serve(data_dir, db_url, port, log)
    try:
        client, token = _console(base)
        client.post("/patients", data={"code": PATIENT, "csrf_token": token})
        saved = client.post(
            "/api/tasks", json={"name": "seven", "yaml": QUESTIONS}, headers={"x-csrf-token": token}
        )
        assert saved.status_code == 200, saved.text
        created = client.post(
            "/sessions",
            data={"patient_code": PATIENT, "task": "seven", "lang": "en", "csrf_token": token},
        )
        assert created.status_code == 303, created.text
        session_id = created.headers["location"].rsplit("/", 1)[-1]
        code = client.get(f"/api/sessions/{session_id}").json()["pairing_code"]
        with ws_client.connect(ws_url, additional_headers={"Cookie": _pair(base, code)}) as ws:
            first = Scheduled(ws, BEFORE)
            _start(client, token, session_id)
            while len(first.answers) < len(BEFORE):
                first.step()
            while True:
                message = json.loads(ws.recv(timeout=30))
                if "id" in message and message.get("type") not in ("status", "restore"):
                    os.kill(process.pid, signal.SIGKILL)
                    break
                first._handle_decoded(message)
    finally:
        if process.poll() is None:
            os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
    running_when_killed = message  # sent, never ended: the act it belongs to is re-asked

    # 2. The server again: the session is interrupted and its page offers Resume.
    process = _serve(data_dir, db_url, port, log)
    try:
        client, token = _console(base)
        page = client.get(f"/sessions/{session_id}").text
        assert 'id="btn-resume-interrupted"' in page and 'id="btn-close-incomplete"' in page
        assert client.get(f"/api/sessions/{session_id}").json()["status"] == "interrupted"
        resumed = client.post(f"/sessions/{session_id}/resume", data={"csrf_token": token})
        assert resumed.status_code == 303, resumed.text
        assert resumed.headers["location"] == f"/sessions/{session_id}"
        state = client.get(f"/api/sessions/{session_id}").json()
        assert state["status"] == "waiting" and state["pairing_code"]
        again = client.post(f"/sessions/{session_id}/resume", data={"csrf_token": token})
        assert again.status_code == 409  # live already

        # 3. A tablet paired with the new code finishes the session.
        cookie = _pair(base, state["pairing_code"])
        with ws_client.connect(ws_url, additional_headers={"Cookie": cookie}) as ws:
            rest = Scheduled(ws, AFTER)
            _start(client, token, session_id)
            rest.play_to_end()
        final = _wait_final(client, session_id)
        audit = client.get("/admin/audit").text
    finally:
        process.terminate()
        process.wait(timeout=30)

    assert final["status"] == "finished", final
    assert final["completeness"]["state"] == "complete"
    # Every item not answered before the kill asked exactly once after it, the one that
    # was running first; none of the four answered ones again.
    assert len(rest.listens) == len(set(rest.listens)) == ITEMS - len(BEFORE)
    assert not set(rest.listens) & set(first.listens)
    assert running_when_killed["act_id"] == rest.listens[0] == "q5_a1"
    assert rest.listens == [f"q{n}_a1" for n in range(len(BEFORE) + 1, ITEMS + 1)]
    assert rest.answers == AFTER
    assert f"session {session_id} resumed" in audit

    store = Store(db_url)
    try:
        answers = [(a.component, a.value) for a in store.answers(session_id)]
        # the same session row: the first four answers unchanged, the rest appended
        assert answers[: len(BEFORE)] == [(f"q{n}", v) for n, v in enumerate(BEFORE, 1)]
        assert answers[len(BEFORE) :] == [
            (f"q{n}", v) for n, v in enumerate(AFTER, len(BEFORE) + 1)
        ]
        view = store.session_view(session_id)
        assert view is not None and view.result is not None
        total = (BEFORE + AFTER).count("yes")
        assert view.result["complete"] is True
        assert view.result["total"] == total
        assert view.result["band"] == "High"
        journal = read_journal(data_dir / "journals" / f"{session_id}.jsonl")
        stored = store.journal(session_id)
        # one journal, numbered on across the kill, in the file and in the database alike
        assert [entry.seq for entry in stored] == list(range(1, len(journal.records) + 1))
        assert [entry.kind for entry in stored] == [r["type"] for r in journal.records]
    finally:
        store.close()
    assert [r["type"] for r in journal.records].count("session") == 1
    assert [r["type"] for r in journal.records].count("resume") == 1
    assert journal.ended
    report = replay_journal(journal.path or "")
    assert report.ok and report.ended, report.summary()
    assert report.answers_replayed == ITEMS
    assert PATIENT not in log.read_text()
