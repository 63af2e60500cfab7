"""Killing the server mid-session loses no answer: after a restart the session is
shown as interrupted with every answer given so far. The server runs as a real
``hriplan serve`` process; a WebSocket client plays the tablet."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

httpx = pytest.importorskip("httpx")
ws_client = pytest.importorskip("websockets.sync.client")
pytest.importorskip("fastapi")

from .conftest import free_port, option_questions, serve_process  # noqa: E402

PATIENT = "PX-4242"
FOUR_QUESTIONS = option_questions("Four questions", 4, ask="Question number {n}?")
PASSWORD = "restart test password"


def _serve(data_dir: Path, port: int, log: Path) -> subprocess.Popen[bytes]:
    return serve_process(data_dir, port, log, "--listen-timeout", "20")


def _add_user(data_dir: Path) -> None:
    """``hriplan user add`` as a newcomer would run it (password from standard input)."""
    created = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "user", "add", "dr-restart",
         "--password-stdin", "--data-dir", str(data_dir)],
        input=PASSWORD + "\n", capture_output=True, text=True, timeout=60,
    )
    assert created.returncode == 0, created.stderr
    assert "clinician 'dr-restart' created" in created.stdout


@pytest.fixture
def server_dir(tmp_path: Path) -> Iterator[Path]:
    from hriplan.web import auth
    from hriplan.web.storage import Store

    data_dir = tmp_path / "data"
    data_dir.mkdir()
    store = Store(f"sqlite:///{data_dir / 'hriplan.db'}")
    store.add_clinician("dr-restart", auth.hash_password(PASSWORD), is_admin=True)
    store.close()
    yield data_dir


def _csrf(html: str) -> str:
    match = re.search(r'name="csrf-token" content="([^"]+)"', html)
    assert match
    return match.group(1)


def _sign_in(base: str) -> tuple[Any, str]:
    client = httpx.Client(base_url=base, follow_redirects=False, timeout=30)
    token = _csrf(client.get("/login").text)
    signed = client.post(
        "/login", data={"username": "dr-restart", "password": PASSWORD, "csrf_token": token}
    )
    assert signed.status_code == 303
    return client, _csrf(client.get("/console").text)


def _play_tablet(base: str, tablet_cookie: str, answers_wanted: int) -> list[str]:
    """Act as the tablet: finish every command, answer the first ``answers_wanted`` listens."""
    given: list[str] = []
    url = base.replace("http://", "ws://") + "/ws/tablet"
    with ws_client.connect(url, additional_headers={"Cookie": tablet_cookie}) as socket:
        while len(given) < answers_wanted:
            message = json.loads(socket.recv(timeout=30))
            kind = message.get("type")
            if kind in ("say", "show_options", "clear_screen", "run_behavior", "call_supervisor"):
                socket.send(json.dumps({"type": "done", "command_id": message["id"]}))
            elif kind == "listen":
                value = message["options"][-1]["value"]
                socket.send(json.dumps(
                    {"type": "answer", "command_id": message["id"], "value": value,
                     "channel": "touch"}
                ))
                given.append(value)
    return given


def test_killed_server_keeps_every_answer_and_shows_the_session_interrupted(
    server_dir: Path, tmp_path: Path
) -> None:
    from hriplan.execution.journal import read_journal
    from hriplan.web.storage import Store

    port = free_port()
    base = f"http://127.0.0.1:{port}"
    log = tmp_path / "server.log"
    process = _serve(server_dir, port, log)
    try:
        client, token = _sign_in(base)
        client.post("/patients", data={"code": PATIENT, "csrf_token": token})
        # A short questionnaire saved from the editor keeps the test quick; three answers
        # are given before the kill, the fourth question is never answered.
        saved = client.post(
            "/api/tasks", json={"name": "four-questions", "yaml": FOUR_QUESTIONS},
            headers={"x-csrf-token": token},
        )
        assert saved.status_code == 200, saved.text
        created = client.post(
            "/sessions",
            data={"patient_code": PATIENT, "task": "four-questions", "lang": "en",
                  "csrf_token": token},
        )
        assert created.status_code == 303, created.text
        session_id = created.headers["location"].rsplit("/", 1)[-1]
        session_page = client.get(created.headers["location"]).text
        code = re.search(r'id="pairing-code">(\d{8})<', session_page)
        assert code
        tablet = httpx.Client(base_url=base, follow_redirects=False, timeout=30)
        paired = tablet.post(
            "/tablet/pair",
            data={"code": code.group(1), "csrf_token": _csrf(tablet.get("/tablet").text)},
        )
        assert paired.status_code == 303
        cookie = "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())

        import threading

        given: list[str] = []
        player = threading.Thread(target=lambda: given.extend(_play_tablet(base, cookie, 3)))
        player.start()
        deadline = time.monotonic() + 30
        started = None
        while started is None and time.monotonic() < deadline:
            response = client.post(
                f"/api/sessions/{session_id}/start", headers={"x-csrf-token": token}, json={}
            )
            started = response if response.status_code == 200 else None
            time.sleep(0.2)
        assert started is not None, "the session did not start"
        player.join(timeout=60)
        assert len(given) == 3
        store = Store(f"sqlite:///{server_dir / 'hriplan.db'}")
        deadline = time.monotonic() + 10
        while len(store.answers(session_id)) < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        store.close()
    finally:
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)

    restarted = _serve(server_dir, port, log)
    try:
        client, _token = _sign_in(base)
        state = client.get(f"/api/sessions/{session_id}").json()
        assert state["status"] == "interrupted"
        page = client.get(f"/sessions/{session_id}").text
        assert "interrupted" in page
        store = Store(f"sqlite:///{server_dir / 'hriplan.db'}")
        stored = [a.value for a in store.answers(session_id) if a.value is not None]
        store.close()
        assert stored == given
        # The answers table lists the three answered items by their option text.
        assert given == ["yes", "yes", "yes"]
        assert page.count("<td>Yes</td>") == 3
        journal = read_journal(server_dir / "journals" / f"{session_id}.jsonl")
        assert journal.header["session_id"] == session_id
        assert not journal.ended
    finally:
        restarted.terminate()
        restarted.wait(timeout=20)
    # No patient data in the server's logs (requests, warnings, tracebacks).
    assert PATIENT not in log.read_text()


@pytest.mark.slow
def test_first_start_prints_a_one_time_setup_link_and_user_add_works(tmp_path: Path) -> None:
    port = free_port()
    log = tmp_path / "first.log"
    process = _serve(tmp_path / "fresh", port, log)
    try:
        match = re.search(r"(http://127\.0\.0\.1:\d+/setup\?token=\S+)", log.read_text())
        assert match, log.read_text()
        client = httpx.Client(follow_redirects=False, timeout=30)
        page = client.get(match.group(1))
        assert page.status_code == 200 and "first clinician account" in page.text
        token = match.group(1).split("token=", 1)[1]
        created = client.post(
            f"http://127.0.0.1:{port}/setup",
            data={"token": token, "username": "first", "password": "first password",
                  "csrf_token": _csrf(page.text)},
        )
        assert created.status_code == 303 and created.headers["location"] == "/console"
        assert client.get(match.group(1)).status_code == 410  # the link worked once
        assert "Clinician console: http://127.0.0.1" in log.read_text()
    finally:
        process.terminate()
        process.wait(timeout=20)
    _add_user(tmp_path / "fresh")
    from hriplan.web.storage import Store

    store = Store(f"sqlite:///{tmp_path / 'fresh' / 'hriplan.db'}")
    assert store.clinician_count() == 2
    store.close()
