"""The resume as a clinician does it, in Chromium: a session started on the console, four
answers tapped on the tablet page, the ``hriplan serve`` process SIGKILLed and started
again, Resume pressed on the session page, the tablet paired with the new code, the rest
tapped; the console shows the finished session with all the answers and the full score."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path
from typing import Any

import pytest

from . import browser_steps as steps
from . import pg
from .conftest import CLINICIAN, free_port, option_questions, serve_process

pytest.importorskip("playwright")

ITEMS = 6
SIX = option_questions("Six questions", ITEMS, titled=True)
TAPS = ["yes", "yes", "no", "yes", "no", "yes"]  # four before the kill, two after


def _tap_turns(tablet: Any, console: Any, values: list[str], asked: list[str]) -> None:
    for value in values:
        assert steps.next_turn(tablet) == "listen"
        asked.append(console.text_content("#now-component") or "")
        steps.tap(tablet, value)


@pytest.mark.slow  # two hriplan serve starts and the taps' reading times: about 40 s here
def test_a_session_killed_after_four_answers_is_resumed_from_the_console(
    tmp_path: Path, pages: tuple[Any, Any]
) -> None:
    from hriplan.web import auth
    from hriplan.web.storage import Store

    console, tablet = pages
    db_url = pg.database_url(pg.WEB_SUITE_DB, tmp_path / "db")
    store = Store(db_url)
    store.add_clinician(CLINICIAN[0], auth.hash_password(CLINICIAN[1]), is_admin=True)
    store.save_task("six", SIX, None)
    store.close()
    data_dir, log, port = tmp_path / "data", tmp_path / "server.log", free_port()
    base = f"http://127.0.0.1:{port}"
    args = ("--db", db_url, "--listen-timeout", "30")
    process = serve_process(data_dir, port, log, *args)
    asked_before: list[str] = []
    try:
        steps.sign_in(console, base)
        steps.register_patient(console, "P-RESUME")
        session_id, code = steps.create_session(console, "P-RESUME", "six")
        steps.pair_tablet(tablet, base, code)
        tablet.check("#mute")
        steps.start(console)
        _tap_turns(tablet, console, TAPS[:4], asked_before)
        store = Store(db_url)
        deadline = time.monotonic() + 10
        while len(store.answers(session_id)) < 4 and time.monotonic() < deadline:
            time.sleep(0.05)
        store.close()
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
        process = serve_process(data_dir, port, log, *args)

        # The console reconnects by itself and shows the session interrupted.
        console.wait_for_function(
            "document.getElementById('status').textContent === 'interrupted'", timeout=30_000
        )
        console.reload()
        console.click("#btn-resume-interrupted")
        console.wait_for_function(
            "/^\\d{8}$/.test(document.getElementById('pairing-code').textContent.trim())",
            timeout=30_000,
        )
        assert console.text_content("#status") == "waiting"
        new_code = (console.text_content("#pairing-code") or "").strip()
        assert new_code != code
        steps.pair_tablet(tablet, base, new_code)
        tablet.check("#mute")
        steps.start(console)
        asked_after: list[str] = []
        _tap_turns(tablet, console, TAPS[4:], asked_after)
        assert steps.next_turn(tablet) == "ended"
        assert steps.wait_final(console) == "finished"
        assert steps.score_shown(console) == str(TAPS.count("yes"))
        assert console.locator("#answers tbody tr").count() == ITEMS
        assert console.locator("#completeness").is_hidden()
    finally:
        process.terminate()
        process.wait(timeout=30)
    assert asked_before == [f"Item {n}" for n in range(1, 5)]
    assert asked_after == ["Item 5", "Item 6"]  # the rest, each once
    store = Store(db_url)
    try:
        answers = [(a.component, a.value) for a in store.answers(session_id)]
    finally:
        store.close()
    assert answers == [(f"q{n}", v) for n, v in enumerate(TAPS, start=1)]
