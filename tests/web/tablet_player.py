"""A scripted tablet over the real WebSocket protocol, and a short questionnaire to play."""

from __future__ import annotations

import json
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import httpx
from websockets.sync.client import ClientConnection, connect

from .conftest import CLINICIAN, RunningServer, option_questions

FOUR_QUESTIONS = option_questions("Four questions", 4, ask="Question number {n}?")
#: Commands that end with ``done`` (anything else the player does not know, too).
DONE_COMMANDS = ("say", "show_options", "clear_screen", "run_behavior", "call_supervisor")

Frame = str | bytes
#: Called for each command before the player's reply: junk frames to send first.
JunkSource = Callable[[dict[str, Any], frozenset[int]], list[Frame]]


def csrf_of(html: str) -> str:
    match = re.search(r'name="csrf-token" content="([^"]+)"', html)
    assert match, "page has no CSRF token"
    return match.group(1)


def signed_in(server: RunningServer) -> tuple[httpx.Client, str]:
    client = httpx.Client(base_url=server.base_url, follow_redirects=False, timeout=30)
    token = csrf_of(client.get("/login").text)
    client.post(
        "/login", data={"username": CLINICIAN[0], "password": CLINICIAN[1], "csrf_token": token}
    )
    return client, csrf_of(client.get("/console").text)


@dataclass
class PairedSession:
    """A session created on the console, with a tablet cookie paired to it."""

    server: RunningServer
    client: httpx.Client
    csrf: str
    session_id: str
    tablet_cookie: str

    def start(self) -> None:
        response = self.client.post(
            f"/api/sessions/{self.session_id}/start", headers={"x-csrf-token": self.csrf},
            json={},
        )
        assert response.status_code == 200, response.text

    def connect(self) -> ClientConnection:
        url = self.server.base_url.replace("http://", "ws://") + "/ws/tablet"
        return connect(url, additional_headers={"Cookie": self.tablet_cookie})

    def status(self) -> str:
        state = self.client.get(f"/api/sessions/{self.session_id}").json()
        return str(state["status"])

    def wait_final(self, timeout_s: float = 30) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            status = self.status()
            if status not in ("waiting", "running", "paused"):
                return status
            time.sleep(0.05)
        raise AssertionError(f"the session is still {self.status()}")


def paired_session(server: RunningServer, patient: str, task_yaml: str = FOUR_QUESTIONS,
                   task_name: str = "four-questions",
                   form: dict[str, str] | None = None) -> PairedSession:
    """A session of a (registered if new) patient, paired; ``form``: more start-form fields."""
    client, token = signed_in(server)
    client.post("/patients", data={"code": patient, "csrf_token": token})
    if server.store.task_yaml(task_name) is None:
        saved = client.post("/api/tasks", json={"name": task_name, "yaml": task_yaml},
                            headers={"x-csrf-token": token})
        assert saved.status_code == 200, saved.text
    created = client.post(
        "/sessions",
        data={"patient_code": patient, "task": task_name, "lang": "en", "csrf_token": token,
              **(form or {})},
    )
    assert created.status_code == 303, created.text
    session_id = created.headers["location"].rsplit("/", 1)[-1]
    live = server.app.state.manager.get(session_id)
    tablet = httpx.Client(base_url=server.base_url, follow_redirects=False, timeout=30)
    paired = tablet.post(
        "/tablet/pair",
        data={"code": live.pairing_code, "csrf_token": csrf_of(tablet.get("/tablet").text)},
    )
    assert paired.status_code == 303, paired.text
    cookie = "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())
    return PairedSession(server, client, token, session_id, cookie)


@dataclass
class Player:
    """Plays the patient: ends every command, answers each listen with its last option."""

    socket: ClientConnection
    junk: JunkSource | None = None
    answers: list[str] = field(default_factory=list)
    errors: list[dict[str, Any]] = field(default_factory=list)
    junk_sent: int = 0
    junk_expecting_error: int = 0
    open_ids: set[int] = field(default_factory=set)
    seen: list[str] = field(default_factory=list)
    ended: bool = False

    def reply_for(self, command: dict[str, Any]) -> dict[str, Any]:
        if command["type"] == "listen":
            options = command.get("options") or [{"value": "yes"}]
            return {"type": "answer", "command_id": command["id"],
                    "value": options[-1]["value"], "channel": "touch"}
        return {"type": "done", "command_id": command["id"]}

    def handle_command(self, command: dict[str, Any]) -> None:
        self.open_ids.add(int(command["id"]))
        if self.junk is not None:
            for frame in self.junk(command, frozenset(self.open_ids)):
                self.socket.send(frame)
                self.junk_sent += 1
                self.junk_expecting_error += _expects_error(frame)
        reply = self.reply_for(command)
        self.socket.send(json.dumps(reply))
        self.open_ids.discard(int(command["id"]))
        if reply["type"] == "answer":
            self.answers.append(reply["value"])

    def step(self, timeout_s: float = 30) -> dict[str, Any]:
        """Receive and handle one message; return it."""
        message: dict[str, Any] = json.loads(self.socket.recv(timeout=timeout_s))
        self.seen.append(str(message.get("type")))
        self._handle_decoded(message)
        return message

    def play_to_end(self, timeout_s: float = 60) -> None:
        deadline = time.monotonic() + timeout_s
        while not self.ended:
            assert time.monotonic() < deadline, f"the session did not end: {self.seen[-20:]}"
            self.step()

    def play_until(self, kind: str, timeout_s: float = 30) -> dict[str, Any]:
        """Handle messages until one of ``kind`` arrives; return it unanswered."""
        deadline = time.monotonic() + timeout_s
        while True:
            assert time.monotonic() < deadline, f"no {kind} came: {self.seen[-20:]}"
            message: dict[str, Any] = json.loads(self.socket.recv(timeout=timeout_s))
            if message.get("type") == kind:
                return message
            self.seen.append(str(message.get("type")))
            if message.get("type") == "restore":
                pending = [p for p in message.get("pending", []) if p.get("type") == kind]
                if pending:
                    return pending[0]
            self._handle_decoded(message)

    def _handle_decoded(self, message: dict[str, Any]) -> None:
        kind = message.get("type")
        if kind == "ping":
            self.socket.send(json.dumps({"type": "pong"}))
        elif kind == "error":
            self.errors.append(message)
        elif kind == "ended":
            self.ended = True
        elif kind == "restore":
            for pending in message.get("pending", []):
                self.handle_command(pending)
        elif kind != "status" and "id" in message:
            self.handle_command(message)


def _expects_error(frame: Frame) -> int:
    """1 unless the frame is a heartbeat pong (the one message with no reply)."""
    try:
        decoded = json.loads(frame)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return 1
    return 0 if isinstance(decoded, dict) and decoded.get("type") == "pong" else 1
