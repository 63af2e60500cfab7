"""Sign-in, CSRF, cookies, first-run setup, pairing and upload limits over real HTTP."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

httpx = pytest.importorskip("httpx")
pytest.importorskip("fastapi")

from .conftest import CLINICIAN, RunningServer, start_server  # noqa: E402


def csrf_of(html: str) -> str:
    match = re.search(r'name="csrf-token" content="([^"]+)"', html)
    assert match, "page has no CSRF token"
    return match.group(1)


def signed_in(server: RunningServer) -> tuple[Any, str]:
    client = httpx.Client(base_url=server.base_url, follow_redirects=False, timeout=10)
    token = csrf_of(client.get("/login").text)
    response = client.post(
        "/login",
        data={"username": CLINICIAN[0], "password": CLINICIAN[1], "csrf_token": token},
    )
    assert response.status_code == 303 and response.headers["location"] == "/console"
    console = client.get("/console")
    assert console.status_code == 200
    return client, csrf_of(console.text)


def test_pages_need_a_signed_in_clinician(web_server: RunningServer) -> None:
    client = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    page = client.get("/console", headers={"accept": "text/html"})
    assert page.status_code == 303 and page.headers["location"] == "/login"
    assert client.get("/api/sessions/abc").status_code == 401
    assert client.get("/editor", headers={"accept": "text/html"}).status_code == 303


def test_wrong_password_is_refused(web_server: RunningServer) -> None:
    client = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    token = csrf_of(client.get("/login").text)
    response = client.post(
        "/login", data={"username": CLINICIAN[0], "password": "nope nope", "csrf_token": token}
    )
    assert response.status_code == 401
    assert "wrong user name or password" in response.text
    assert client.get("/api/sessions/x").status_code == 401


def test_cookie_flags(web_server: RunningServer) -> None:
    client = httpx.Client(base_url=web_server.base_url)
    response = client.get("/login")
    cookie = response.headers["set-cookie"].lower()
    assert "httponly" in cookie and "samesite=strict" in cookie
    attributes = [part.strip() for part in cookie.split(";")]
    assert "secure" not in attributes  # plain http on loopback: a Secure cookie would be lost
    https = start_server(web_server.config.data_dir.parent / "https", cookie_secure=True)
    try:
        secure_cookie = httpx.get(https.base_url + "/login").headers["set-cookie"].lower()
        assert "secure" in [part.strip() for part in secure_cookie.split(";")]
    finally:
        https.stop()


def test_state_changes_need_the_csrf_token(web_server: RunningServer) -> None:
    client, token = signed_in(web_server)
    assert client.post("/patients", data={"code": "P-1"}).status_code == 403
    wrong = client.post("/patients", data={"code": "P-1", "csrf_token": "forged"})
    assert wrong.status_code == 403
    cross = client.post(
        "/patients",
        data={"code": "P-1", "csrf_token": token},
        headers={"origin": "http://evil.example"},
    )
    assert cross.status_code == 403
    assert web_server.store.patient_id("P-1") is None
    ok = client.post("/patients", data={"code": "P-1", "csrf_token": token})
    assert ok.status_code == 303
    assert web_server.store.patient_id("P-1") is not None
    # JSON API: header token.
    assert client.post("/api/tasks/check", json={"yaml": "x: 1"}).status_code == 403
    checked = client.post(
        "/api/tasks/check", json={"yaml": "x: 1"}, headers={"x-csrf-token": token}
    )
    assert checked.status_code == 200 and checked.json()["issues"]


def test_logout_ends_the_session(web_server: RunningServer) -> None:
    client, token = signed_in(web_server)
    assert client.post("/logout", data={"csrf_token": token}).status_code == 303
    assert client.get("/api/sessions/x").status_code == 401


def test_first_run_setup_link_works_once(tmp_path: Path) -> None:
    server = start_server(tmp_path / "with-account")
    try:
        client = httpx.Client(base_url=server.base_url, follow_redirects=False)
        assert server.app.state.issue_setup_token() is None
        assert client.get("/setup", params={"token": "x"}).status_code == 410
    finally:
        server.stop()
    fresh = _bare_server(tmp_path / "bare")
    try:
        token = fresh.app.state.issue_setup_token()
        client = httpx.Client(base_url=fresh.base_url, follow_redirects=False)
        assert client.get("/setup", params={"token": "wrong"}).status_code == 403
        page = client.get("/setup", params={"token": token})
        assert page.status_code == 200
        form = {"token": token, "username": "admin", "password": "short",
                "csrf_token": csrf_of(page.text)}
        assert client.post("/setup", data=form).status_code == 400
        form["password"] = "a proper password"
        created = client.post("/setup", data=form)
        assert created.status_code == 303 and created.headers["location"] == "/console"
        assert client.get("/console").status_code == 200
        other = httpx.Client(base_url=fresh.base_url, follow_redirects=False)
        again = other.get("/setup", params={"token": token})
        assert again.status_code == 410
    finally:
        fresh.stop()


def _bare_server(data_dir: Path) -> RunningServer:
    """A server with no clinician account (``start_server`` adds the test one)."""
    import threading
    import time

    import uvicorn

    from hriplan.web.app import build_app
    from hriplan.web.config import WebConfig

    from .conftest import free_port

    config = WebConfig(data_dir=data_dir)
    app = build_app(config)
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.02)
    return RunningServer(f"http://127.0.0.1:{port}", app, config, server, thread)


def test_tablet_without_code_sees_nothing(web_server: RunningServer) -> None:
    client, token = signed_in(web_server)
    client.post("/patients", data={"code": "P-7", "csrf_token": token})
    created = client.post(
        "/sessions",
        data={"patient_code": "P-7", "task": "barthel", "lang": "en", "csrf_token": token},
    )
    assert created.status_code == 303, created.text
    session_id = created.headers["location"].rsplit("/", 1)[-1]
    live = web_server.app.state.manager.get(session_id)
    code = live.pairing_code
    stranger = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    page = stranger.get("/tablet")
    assert "Pairing code" in page.text and session_id not in page.text
    stranger_token = csrf_of(page.text)
    wrong = "000000" if code != "000000" else "111111"
    refused = stranger.post("/tablet/pair", data={"code": wrong, "csrf_token": stranger_token})
    assert refused.status_code == 403
    assert stranger.get(f"/api/sessions/{session_id}").status_code == 401
    tablet = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    tablet_token = csrf_of(tablet.get("/tablet").text)
    paired = tablet.post("/tablet/pair", data={"code": code, "csrf_token": tablet_token})
    assert paired.status_code == 303
    assert "hriplan_tablet" in paired.headers["set-cookie"]
    assert 'id="tablet"' in tablet.get("/tablet").text
    # The code was one-time: a second tablet cannot reuse it.
    late = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    late_token = csrf_of(late.get("/tablet").text)
    reused = late.post("/tablet/pair", data={"code": code, "csrf_token": late_token})
    assert reused.status_code == 403
    # A tablet cookie is no clinician login.
    assert tablet.get(f"/api/sessions/{session_id}").status_code == 401
    # Another site cannot use the tablet's cookie over a WebSocket (cross-site hijacking).
    ws_client = pytest.importorskip("websockets.sync.client")
    url = web_server.base_url.replace("http://", "ws://") + "/ws/tablet"
    cookie = "; ".join(f"{k}={v}" for k, v in tablet.cookies.items())
    closed_type = pytest.importorskip("websockets.exceptions").ConnectionClosed
    with ws_client.connect(
        url, additional_headers={"Cookie": cookie, "Origin": "http://evil.example"}
    ) as socket, pytest.raises(closed_type) as closed:
        socket.recv(timeout=5)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 4403
    with ws_client.connect(url, additional_headers={"Cookie": cookie}) as socket:
        assert json.loads(socket.recv(timeout=5))["type"] == "restore"
    # A new pairing code revokes the paired tablet; the new code pairs another one.
    renewed = client.post(
        f"/api/sessions/{session_id}/pairing", headers={"x-csrf-token": token}, json={}
    )
    assert renewed.status_code == 200
    new_code = renewed.json()["pairing_code"]
    assert new_code != code and 'id="tablet"' not in tablet.get("/tablet").text
    again = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    again_token = csrf_of(again.get("/tablet").text)
    assert again.post(
        "/tablet/pair", data={"code": new_code, "csrf_token": again_token}
    ).status_code == 303
    assert 'id="tablet"' in again.get("/tablet").text


def test_uploads_are_limited_and_checked(web_server: RunningServer) -> None:
    client, token = signed_in(web_server)
    limit = web_server.config.max_upload_bytes
    big = client.post(
        "/editor/upload",
        data={"csrf_token": token},
        files={"file": ("big.yaml", b"a: 1\n" * (limit // 4), "text/yaml")},
    )
    assert big.status_code == 413 and "too large" in big.text
    binary = client.post(
        "/editor/upload",
        data={"csrf_token": token},
        files={"file": ("bad.yaml", b"\xff\xfe\x00bad", "text/yaml")},
    )
    assert binary.status_code == 400 and "UTF-8" in binary.text
    good = client.post(
        "/editor/upload",
        data={"csrf_token": token},
        files={"file": ("mine.yaml", b"title: Mine\ncomponents: []\n", "text/yaml")},
    )
    assert good.status_code == 200 and "title: Mine" in good.text
    saved = client.post(
        "/api/tasks",
        json={"name": "mine", "yaml": "title: Mine\ncomponents: []\n"},
        headers={"x-csrf-token": token},
    )
    assert saved.status_code == 422 and saved.json()["issues"]
    assert web_server.store.task_yaml("mine") is None


def test_spanish_session_gets_a_spanish_tablet(web_server: RunningServer) -> None:
    client, token = signed_in(web_server)
    client.post("/patients", data={"code": "P-ES1", "csrf_token": token})
    created = client.post(
        "/sessions",
        data={"patient_code": "P-ES1", "task": "barthel", "lang": "es", "csrf_token": token},
    )
    assert created.status_code == 303, created.text
    live = web_server.app.state.manager.get(created.headers["location"].rsplit("/", 1)[-1])
    tablet = httpx.Client(base_url=web_server.base_url, follow_redirects=False)
    paired = tablet.post(
        "/tablet/pair",
        data={"code": live.pairing_code, "csrf_token": csrf_of(tablet.get("/tablet").text)},
    )
    assert paired.status_code == 303
    page = tablet.get("/tablet").text
    assert '<html lang="es">' in page and "Necesito ayuda" in page
    refused = client.post(
        "/sessions",
        data={"patient_code": "P-ES1", "task": "barthel", "lang": "fr", "csrf_token": token},
    )
    assert refused.status_code == 400 and "unsupported language" in refused.text


def test_clean_server_stop_marks_live_sessions_interrupted(tmp_path: Path) -> None:
    server = start_server(tmp_path / "data")
    client, token = signed_in(server)
    client.post("/patients", data={"code": "P-STOP", "csrf_token": token})
    created = client.post(
        "/sessions",
        data={"patient_code": "P-STOP", "task": "barthel", "lang": "en", "csrf_token": token},
    )
    session_id = created.headers["location"].rsplit("/", 1)[-1]
    server.stop()
    from hriplan.web.storage import Store

    store = Store(server.config.database_url)
    view = store.session_view(session_id)
    store.close()
    assert view is not None and view.status == "interrupted"
    assert view.end_reason == "the server was shut down"
