"""End-to-end sessions in a real browser: the console starts a Barthel session, the
tablet page plays the patient, the console shows the live state and the score."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from . import browser_steps as steps
from .conftest import RunningServer

pytest.importorskip("playwright")


def barthel_choices() -> tuple[dict[str, str], int]:
    """An answer for every Barthel item (cycling through the options) and its total."""
    from hriplan.model.loading import load_task

    task = load_task("barthel")
    choices: dict[str, str] = {}
    total = 0
    for index, component in enumerate(task.components):
        for act in component.acts:
            if act.answer is not None and act.answer.options:
                option = act.answer.options[index % len(act.answer.options)]
                choices[component.id] = option.id
                total += int(option.points)
    return choices, int(total)


def _open_session(server: RunningServer, console: Any, tablet: Any, patient: str) -> Any:
    steps.sign_in(console, server.base_url)
    steps.register_patient(console, patient)
    session_id, code = steps.create_session(console, patient, "barthel")
    steps.pair_tablet(tablet, server.base_url, code)
    steps.start(console)
    live = server.app.state.manager.get(session_id)
    assert live is not None
    return live


def test_barthel_session_answered_on_the_tablet_is_scored_on_the_console(
    shared_server: RunningServer, pages: tuple[Any, Any], tmp_path: Path
) -> None:
    console, tablet = pages
    choices, expected_total = barthel_choices()
    assert len(choices) == 10
    live = _open_session(shared_server, console, tablet, "P-0001")
    screens = tmp_path / "screens"
    answered: dict[str, str] = {}
    while steps.next_turn(tablet) == "listen":
        component = live.component
        shown = dict(steps.options_shown(tablet))
        assert choices[component] in shown, (component, shown)
        steps.tap(tablet, choices[component])
        if not answered:  # after the tap: the listen timeout is short
            steps.screenshot(console, screens, "console-live")
        answered[component] = choices[component]
    assert steps.wait_final(console) == "finished"
    assert answered == choices
    stored = {a.component: a.value for a in shared_server.store.answers(live.session_id)}
    assert stored == choices
    rows = console.locator("#answers tbody tr")
    assert rows.count() == 10
    points = console.eval_on_selector_all(
        "#answers tbody tr", "rows => rows.map(r => r.children[2].textContent.trim())"
    )
    assert sum(int(float(p)) for p in points) == expected_total
    steps.screenshot(console, screens, "console-result")
    steps.screenshot(tablet, screens, "tablet-finished")
    report = console.context.new_page()
    report.goto(f"{shared_server.base_url}/sessions/{live.session_id}/report")
    assert "P-0001" in (report.text_content("main") or "")
    assert report.locator("#answers tbody tr").count() == 10
    steps.screenshot(report, screens, "report")
    assert len(list(screens.glob("*.png"))) == 4
    assert steps.score_shown(console) == str(expected_total)
    assert console.text_content("#score-band")
    assert steps.score_shown(report) == str(expected_total)


def test_unanswered_item_is_repeated_after_a_replan(
    shared_server: RunningServer, pages: tuple[Any, Any], tmp_path: Path
) -> None:
    console, tablet = pages
    live = _open_session(shared_server, console, tablet, "P-0002")
    assert steps.next_turn(tablet) == "listen"
    first_component = live.component
    first_question = tablet.text_content("#act-text")
    # Say nothing: the page's no-answer timeout ends the listen.
    tablet.wait_for_function("document.getElementById('listening').hidden", timeout=10_000)
    assert steps.next_turn(tablet) == "listen"
    assert live.component == first_component
    repeated = tablet.text_content("#act-text")
    # Answer at once (the listen timeout is short), then look at both pages.
    value = steps.options_shown(tablet)[0][0]
    steps.tap(tablet, value)
    assert repeated and repeated != first_question  # the phrasing for the repetition
    assert "again" in repeated
    assert live.replans, "no replan after the missing answer"
    console.wait_for_function("document.querySelectorAll('#replans li').length > 0")
    steps.screenshot(console, tmp_path / "screens", "console-replan")
    steps.screenshot(tablet, tmp_path / "screens", "tablet-repeat")
    stored = shared_server.store.answers(live.session_id)
    attempts = [(a.component, a.value, a.attempt) for a in stored]
    assert attempts[:2] == [(first_component, None, 1), (first_component, value, 2)]
    # "Change my last answer": the robot offers the change and listens again.
    tablet.click("#change")
    tablet.wait_for_function(
        "document.getElementById('act-text').textContent.includes('new answer')",
        timeout=15_000,
    )
    # ...for the item answered last, even though the next item was already showing
    assert live.component == first_component
    assert steps.next_turn(tablet) == "listen"
    # A reloaded tablet page gets the open question back and the session goes on.
    tablet.reload()
    assert _a_tap_is_stored(shared_server, live, tablet), "no tapped answer stored after reload"
    console.click("#btn-stop")
    assert steps.wait_final(console) == "stopped"


def _a_tap_is_stored(server: RunningServer, live: Any, tablet: Any, tries: int = 3) -> bool:
    """Tap the last option of the question shown until one tap is stored.

    With 1.5 s listens on a loaded machine a question may expire between being read and
    tapped (the late tap is refused, as it should be); then the next question is tapped."""
    for _ in range(tries):
        assert steps.next_turn(tablet) == "listen"
        value = steps.options_shown(tablet)[-1][0]
        before = len(server.store.answers(live.session_id))
        try:
            steps.tap(tablet, value)
        except Exception:  # the button went away with its expired question
            continue
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            if any(a.value == value for a in server.store.answers(live.session_id)[before:]):
                return True
            time.sleep(0.05)
    return False


def test_patient_absent_is_recovered(
    shared_server: RunningServer, pages: tuple[Any, Any], tmp_path: Path
) -> None:
    console, tablet = pages
    live = _open_session(shared_server, console, tablet, "P-0003")
    assert steps.next_turn(tablet) == "listen"
    component = live.component
    console.click("#inject-absent")
    steps.screenshot(tablet, tmp_path / "screens", "tablet-question")  # nobody answers
    # The robot's recovery: it calls the patient back, then asks the item again.
    tablet.wait_for_function(
        "document.getElementById('act-text').textContent.includes('come back')",
        timeout=15_000,
    )
    steps.screenshot(tablet, tmp_path / "screens", "tablet-call-patient")
    # The robot waits for the patient — the session is paused, not running — until back.
    deadline = time.monotonic() + 15
    while live.status != "paused" and time.monotonic() < deadline:
        time.sleep(0.05)
    assert live.status == "paused"
    console.click("#inject-back")
    assert steps.next_turn(tablet) == "listen"
    assert live.component == component
    causes = " ".join(r["cause"] for r in live.replans)
    assert "patient_absent" in causes or "person" in causes, causes
    steps.tap(tablet, steps.options_shown(tablet)[0][0])
    assert steps.next_turn(tablet) == "listen"
    assert live.component != component  # the session went on to the next item
    timeline = console.text_content("#timeline") or ""
    assert "person_lost" in timeline
    steps.screenshot(console, tmp_path / "screens", "console-recovery")
    console.click("#btn-stop")
    assert steps.wait_final(console) == "stopped"


def test_second_tablet_without_the_code_sees_nothing_and_pause_holds(
    shared_server: RunningServer, browser: Any, pages: tuple[Any, Any]
) -> None:
    console, tablet = pages
    live = _open_session(shared_server, console, tablet, "P-0004")
    assert steps.next_turn(tablet) == "listen"
    question = tablet.text_content("#act-text") or ""
    stranger = browser.new_context(bypass_csp=True).new_page()
    stranger.goto(shared_server.base_url + "/tablet")
    assert stranger.locator("#tablet").count() == 0
    assert question not in (stranger.content())
    close_code = stranger.evaluate(
        """() => new Promise(resolve => {
             const ws = new WebSocket('ws://' + location.host + '/ws/tablet');
             ws.onmessage = () => resolve('message');
             ws.onclose = (event) => resolve(event.code);
           })"""
    )
    assert close_code == 4401
    stranger.fill("#code", "000000")
    stranger.click("#pair")
    assert "not valid" in (stranger.text_content("main") or "")
    assert stranger.locator("#tablet").count() == 0
    # The console's pages need a clinician: the stranger is sent to sign in.
    stranger.goto(f"{shared_server.base_url}/sessions/{live.session_id}")
    assert stranger.url.endswith("/login")
    stranger.context.close()
    # Pause holds the next command; resume lets the session go on.
    console.click("#btn-pause")
    console.wait_for_function("document.getElementById('status').textContent === 'paused'")
    deadline = time.monotonic() + 15
    while live.backend.open_commands and time.monotonic() < deadline:
        time.sleep(0.05)  # what was in flight ends (answered or timed out)
    assert not live.backend.open_commands
    sent = live.commands_sent
    time.sleep(1.5)
    assert live.commands_sent == sent and not live.backend.open_commands
    console.click("#btn-resume")
    assert steps.next_turn(tablet) == "listen"
    assert live.commands_sent > sent
    # "I need help" reaches the console as an alert.
    tablet.click("#help")
    console.wait_for_function(
        "document.getElementById('alerts').textContent.includes('I need help')"
    )
    console.click("#btn-stop")
    assert steps.wait_final(console) == "stopped"
