"""An acknowledged answer survives a SIGKILL, on SQLite and on PostgreSQL.

The server acknowledges a tablet's answer by sending the next robot command. The
tablet here kills the real ``hriplan serve`` process the instant that command
arrives; the database must hold every answer given, and, once the server has started
again, every journal record the session's file holds (the records the killed process
had only queued for its group commit are recovered from the file).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

httpx = pytest.importorskip("httpx")
ws_client = pytest.importorskip("websockets.sync.client")
pytest.importorskip("fastapi")

from .conftest import free_port, option_questions  # noqa: E402

USER, PASSWORD = "dr-durable", "durability test password"
QUESTIONS = option_questions("Five questions", 5)


def _serve(data_dir: Path, db_url: str, port: int, log: Path) -> subprocess.Popen[bytes]:
    process = subprocess.Popen(
        [sys.executable, "-m", "hriplan.cli.main", "serve", "--port", str(port),
         "--data-dir", str(data_dir), "--db", db_url, "--listen-timeout", "20"],
        stdout=log.open("ab"), stderr=subprocess.STDOUT,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200:
                return process
        except httpx.HTTPError:
            time.sleep(0.1)
    process.kill()
    raise RuntimeError("hriplan serve did not start:\n" + log.read_text())


def _csrf(html: str) -> str:
    match = re.search(r'name="csrf-token" content="([^"]+)"', html)
    assert match
    return match.group(1)


def _paired_session(base: str) -> tuple[Any, str, str, str]:
    """Sign in, save the task, create a session and pair a tablet with it."""
    client = httpx.Client(base_url=base, follow_redirects=False, timeout=30)
    token = _csrf(client.get("/login").text)
    client.post("/login", data={"username": USER, "password": PASSWORD, "csrf_token": token})
    token = _csrf(client.get("/console").text)
    client.post("/patients", data={"code": "PX-DURABLE", "csrf_token": token})
    saved = client.post("/api/tasks", json={"name": "five-questions", "yaml": QUESTIONS},
                        headers={"x-csrf-token": token})
    assert saved.status_code == 200, saved.text
    created = client.post("/sessions", data={"patient_code": "PX-DURABLE",
                                             "task": "five-questions", "lang": "en",
                                             "csrf_token": token})
    assert created.status_code == 303, created.text
    session_id = created.headers["location"].rsplit("/", 1)[-1]
    code = client.get(f"/api/sessions/{session_id}").json()["pairing_code"]
    tablet = httpx.Client(base_url=base, follow_redirects=False, timeout=30)
    paired = tablet.post("/tablet/pair", data={"code": code,
                                               "csrf_token": _csrf(tablet.get("/tablet").text)})
    assert paired.status_code == 303
    cookie = "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())
    return client, token, session_id, cookie


def test_an_acknowledged_answer_survives_a_sigkill(db_url: str, tmp_path: Path) -> None:
    from hriplan.execution.journal import read_journal
    from hriplan.web import auth
    from hriplan.web.storage import Store

    store = Store(db_url)
    store.add_clinician(USER, auth.hash_password(PASSWORD), is_admin=True)
    store.close()
    data_dir, log, port = tmp_path / "data", tmp_path / "server.log", free_port()
    base = f"http://127.0.0.1:{port}"
    process = _serve(data_dir, db_url, port, log)
    given: list[str] = []
    try:
        client, token, session_id, cookie = _paired_session(base)
        url = base.replace("http://", "ws://") + "/ws/tablet"
        with ws_client.connect(url, additional_headers={"Cookie": cookie}) as socket:
            deadline = time.monotonic() + 30
            while client.post(f"/api/sessions/{session_id}/start",
                              headers={"x-csrf-token": token}, json={}).status_code != 200:
                assert time.monotonic() < deadline, "the session did not start"
                time.sleep(0.1)
            awaiting_ack = False
            while True:
                message = json.loads(socket.recv(timeout=30))
                if "id" not in message:
                    continue
                if awaiting_ack:  # the next command: answer 3 is acknowledged — kill now
                    os.kill(process.pid, signal.SIGKILL)
                    break
                if message["type"] == "listen":
                    value = "yes" if len(given) % 2 == 0 else "no"
                    socket.send(json.dumps({"type": "answer", "command_id": message["id"],
                                            "value": value, "channel": "touch"}))
                    given.append(value)
                    awaiting_ack = len(given) == 3
                else:
                    socket.send(json.dumps({"type": "done", "command_id": message["id"]}))
    finally:
        if process.poll() is None:
            os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)

    store = Store(db_url)
    try:  # straight after the kill, before any recovery
        assert [a.value for a in store.answers(session_id) if a.value is not None] == given
    finally:
        store.close()

    restarted = _serve(data_dir, db_url, port, log)  # marks it interrupted, recovers
    restarted.terminate()
    restarted.wait(timeout=20)
    journal = read_journal(data_dir / "journals" / f"{session_id}.jsonl")
    store = Store(db_url)
    try:
        view = store.session_view(session_id)
        assert view is not None and view.status == "interrupted"
        stored = store.journal(session_id)
        assert [entry.seq for entry in stored] == list(range(1, len(journal.records) + 1))
        assert [entry.kind for entry in stored] == [r["type"] for r in journal.records]
        judged = [entry.payload.get("value") for entry in stored if entry.kind == "answer"]
        assert judged == given
    finally:
        store.close()
