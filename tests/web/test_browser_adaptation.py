"""In Chromium: a patient whose profile was learned from a simulated hearing-loss patient is
offered adaptation on the start form; the session page says what is adapted and why; the
tablet page carries out the adapted session (its ``adapt`` behaviours) to the end; the
patient page shows the profile, learned from that session too, and resets it."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from . import browser_steps as steps
from .conftest import RunningServer
from .tablet_player import FOUR_QUESTIONS

pytest.importorskip("playwright")
pytest.importorskip("sqlalchemy")


def test_the_console_shows_the_adaptation_and_the_profile(
    shared_server: RunningServer, pages: tuple[Any, Any], tmp_path: Path
) -> None:
    from .test_adaptation import hearing_loss_profile

    console, tablet = pages
    store = shared_server.store
    if store.task_yaml("four-questions") is None:
        store.save_task("four-questions", FOUR_QUESTIONS, None)
    steps.sign_in(console, shared_server.base_url)
    steps.register_patient(console, "P-BROWSER")
    patient = store.patient_id("P-BROWSER")
    assert patient is not None
    store.save_profile(patient, hearing_loss_profile("P-BROWSER"))
    steps.register_patient(console, "P-CPLAIN")  # no profile
    console.reload()
    option = console.locator("#session-patient option[value='P-BROWSER']")
    assert "profile of 1 session" in (option.text_content() or "")
    console.select_option("#session-patient", "P-CPLAIN")
    assert not console.is_checked("#session-adapt")  # off by default without a profile
    console.select_option("#session-patient", "P-BROWSER")
    assert console.is_checked("#session-adapt")  # on by default with one

    session_id, code = steps.create_session(console, "P-BROWSER", "four-questions")
    lines = console.locator("#adaptation .adaptation-line")
    assert lines.count() == 1
    shown = lines.first.text_content() or ""
    assert shown.startswith("Adapted: q1, q2, q3, q4: the tablet's buttons first")
    assert "because option questions not understood" in shown
    screens = tmp_path / "screens"
    steps.screenshot(console, screens, "session-adapted")

    steps.pair_tablet(tablet, shared_server.base_url, code)
    steps.start(console)
    taps = 0
    while steps.next_turn(tablet) == "listen":
        steps.tap(tablet, "yes")
        taps += 1
    assert taps == 4
    assert steps.wait_final(console) == "finished"
    assert [a.value for a in store.answers(session_id) if a.value] == ["yes"] * 4
    assert "adapted: q1, q2, q3, q4" in (console.text_content("#timeline") or "")
    report = console.context.new_page()
    report.goto(f"{shared_server.base_url}/sessions/{session_id}/report")
    assert "adapted to the patient: q1" in (report.text_content("#report-adaptation") or "")
    report.close()

    deadline = time.monotonic() + 20  # learned just after the final status is stored
    while store.profile_sessions([patient]) != {patient: 2}:
        assert time.monotonic() < deadline, store.profile_sessions([patient])
        time.sleep(0.05)
    console.goto(f"{shared_server.base_url}/patients/P-BROWSER")
    summary = console.text_content("#profile-summary") or ""
    assert "Learned from 2 sessions" in summary
    assert console.locator("#profile-rates tbody tr").count() >= 1
    assert "Tablet buttons (touch)" in (console.text_content("#profile-channels") or "")
    assert console.locator(".next-adaptation[data-task='four-questions']").count() == 1
    steps.screenshot(console, screens, "patient-profile")
    console.click("#profile-reset")
    console.wait_for_selector("#no-profile")
    assert store.profile_sessions([patient]) == {}
