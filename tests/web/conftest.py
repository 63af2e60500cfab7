"""Fixtures of the web tests: a real server on 127.0.0.1 and a headless Chromium."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from . import pg

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
CLINICIAN = ("dr-test", "a long test password")
#: A server for quick tests: short listens, no wait for speech or reading.
FAST: dict[str, Any] = {
    "listen_timeout_s": 1.5,
    "speech_timeout_cap_s": 0.15,
    "reading_min_s": 0.05,
    "reading_words_per_minute": 100_000.0,
}
# Playwright's wait_for_function evaluates its predicate with eval, which the pages'
# Content-Security-Policy forbids: tests that wait on predicates open their contexts with
# bypass_csp=True; test_browser_display.py drives pages with the policy enforced.


def serve_process(data_dir: Path, port: int, log: Path, *extra: str) -> subprocess.Popen[bytes]:
    """``hriplan serve`` as a real process, once it answers its health check."""
    import httpx

    handle = log.open("ab")
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "hriplan.cli.main",
            "serve",
            "--port",
            str(port),
            "--data-dir",
            str(data_dir),
            *extra,
        ],
        stdout=handle,
        stderr=subprocess.STDOUT,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200:
                return process
        except httpx.HTTPError:
            time.sleep(0.1)
    process.kill()
    raise RuntimeError("hriplan serve did not start:\n" + log.read_text())


def option_questions(
    title: str,
    count: int,
    *,
    ask: str = "Question {n}?",
    titled: bool = False,
    bands: Sequence[tuple[int, int, str]] = (),
) -> str:
    """The task the server tests play: ``count`` option items ``q1``… (No 0 points, Yes 1),
    titled "Item n" if ``titled``, with interpretation ``bands`` (min, max, label) if any."""
    items = "".join(
        f"  - id: q{n}\n"
        + (f"    title: Item {n}\n" if titled else "")
        + f"""    acts:
      - ask: {ask.format(n=n)}
        answer:
          type: option
          options:
            - {{id: "no", text: "No", points: 0}}
            - {{id: "yes", text: "Yes", points: 1}}
"""
        for n in range(1, count + 1)
    )
    scoring = "".join(
        f"    - {{min: {low}, max: {high}, label: {label}}}\n" for low, high, label in bands
    )
    text = f"title: {title}\ncomponents:\n{items}"
    return text + f"scoring:\n  bands:\n{scoring}" if bands else text


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@dataclass
class RunningServer:
    base_url: str
    app: Any
    config: Any
    server: Any
    thread: threading.Thread

    @property
    def store(self) -> Any:
        return self.app.state.store

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=15)


def start_server(data_dir: Path, **config: Any) -> RunningServer:
    """Run the app with uvicorn in a thread until it accepts connections."""
    uvicorn = pytest.importorskip("uvicorn")
    from hriplan.web import auth
    from hriplan.web.app import build_app
    from hriplan.web.config import WebConfig

    if "db_url" not in config and pg.WEB_SUITE_DB == "postgresql":
        config["db_url"] = pg.database_url("postgresql", data_dir)
    web_config = WebConfig(data_dir=data_dir, **config)
    app = build_app(web_config)
    store = app.state.store
    if store.clinician_by_name(CLINICIAN[0]) is None:
        store.add_clinician(CLINICIAN[0], auth.hash_password(CLINICIAN[1]), is_admin=True)
    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning", lifespan="on")
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the test server did not start")
        time.sleep(0.02)
    return RunningServer(f"http://127.0.0.1:{port}", app, web_config, server, thread)


@pytest.fixture(scope="session", autouse=True)
def _stop_postgres() -> Iterator[None]:
    """The throwaway PostgreSQL server (if a test started one) stops with the test run."""
    yield
    pg.stop_shared()


@pytest.fixture(params=["sqlite", "postgresql"])
def db_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh, empty database: SQLite, then a real PostgreSQL server (see ``pg``)."""
    return pg.database_url(str(request.param), tmp_path / "db")


@pytest.fixture
def web_server(tmp_path: Path) -> Iterator[RunningServer]:
    pytest.importorskip("fastapi")
    running = start_server(tmp_path / "data", seed=7, **FAST)
    try:
        yield running
    finally:
        running.stop()


@pytest.fixture(scope="module")
def shared_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RunningServer]:
    """One server for a module's browser tests (a task is prepared once per server)."""
    pytest.importorskip("fastapi")
    running = start_server(tmp_path_factory.mktemp("shared") / "data", **FAST)
    try:
        yield running
    finally:
        running.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless Chromium for one module. Not session-wide: Playwright's sync API keeps an
    event loop running in the main thread, which would break later ``asyncio.run`` tests."""
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    with sync_api.sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield launched
        finally:
            launched.close()


@pytest.fixture
def pages(browser: Any) -> Iterator[tuple[Any, Any]]:
    console_context = browser.new_context(viewport={"width": 1280, "height": 900}, bypass_csp=True)
    tablet_context = browser.new_context(viewport={"width": 820, "height": 1180}, bypass_csp=True)
    try:
        yield console_context.new_page(), tablet_context.new_page()
    finally:
        console_context.close()
        tablet_context.close()
