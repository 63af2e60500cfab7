"""What a clinician and a patient do in the browser, as reusable Playwright steps."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .conftest import CLINICIAN

FINAL = ("finished", "supervisor", "stopped", "interrupted", "failed")
STEP_TIMEOUT_MS = 20_000


def sign_in(page: Any, base_url: str) -> None:
    page.goto(base_url + "/login")
    page.fill("#username", CLINICIAN[0])
    page.fill("#password", CLINICIAN[1])
    page.click("#sign-in")
    page.wait_for_url("**/console")


def register_patient(page: Any, code: str) -> None:
    page.fill("#patient-code", code)
    page.click("#add-patient")
    page.wait_for_url("**/console")


def create_session(page: Any, patient: str, task: str, lang: str = "en") -> tuple[str, str]:
    """Create a session on the console; return (session id, pairing code)."""
    page.select_option("#session-patient", patient)
    page.select_option("#session-task", task)
    page.select_option("#session-lang", lang)
    page.click("#create-session")
    page.wait_for_url("**/sessions/*")
    session_id = page.url.rsplit("/", 1)[-1]
    code = (page.text_content("#pairing-code") or "").strip()
    assert code.isdigit(), f"no pairing code shown: {code!r}"
    return session_id, code


def pair_tablet(tablet: Any, base_url: str, code: str) -> None:
    tablet.goto(base_url + "/tablet")
    tablet.fill("#code", code)
    tablet.click("#pair")
    tablet.wait_for_selector("#tablet")


def start(console: Any) -> None:
    console.wait_for_function(
        "document.getElementById('tablet-state').textContent === 'tablet connected'",
        timeout=STEP_TIMEOUT_MS,
    )
    console.wait_for_selector("#btn-start:not([disabled])")
    console.click("#btn-start")
    console.wait_for_function(
        "document.getElementById('status').textContent !== 'waiting'", timeout=STEP_TIMEOUT_MS
    )


WAIT_FOR_TURN = """
() => {
  const listening = !document.getElementById('listening').hidden;
  const buttons = document.querySelectorAll('#options button');
  if (listening && buttons.length > 0) return 'listen';
  if (document.getElementById('help').disabled) return 'ended';
  return null;
}
"""


def next_turn(tablet: Any, timeout_ms: int = STEP_TIMEOUT_MS) -> str:
    """Wait until the tablet asks for an answer ('listen') or the session ended ('ended')."""
    handle = tablet.wait_for_function(WAIT_FOR_TURN, timeout=timeout_ms)
    return str(handle.json_value())


def options_shown(tablet: Any) -> list[tuple[str, str]]:
    """(value, text) of every answer button on the tablet."""
    values: list[tuple[str, str]] = tablet.eval_on_selector_all(
        "#options button", "els => els.map(e => [e.dataset.value || '', e.textContent])"
    )
    return [(str(v), str(t)) for v, t in values]


def tap(tablet: Any, value: str) -> None:
    tablet.click(f"#options button[data-value='{value}']")
    tablet.wait_for_function("document.getElementById('listening').hidden")


def wait_final(console: Any, timeout_ms: int = 60_000) -> str:
    console.wait_for_function(
        f"{list(FINAL)!r}.includes(document.getElementById('status').textContent)",
        timeout=timeout_ms,
    )
    return str(console.text_content("#status"))


def screenshot(page: Any, folder: Path, name: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.png"
    page.screenshot(path=str(path), full_page=True)
    assert path.stat().st_size > 1000
    return path


def score_shown(console: Any) -> str:
    """The total the console shows (scored by hriplan.clinical)."""
    console.wait_for_selector("#score-total")
    return (console.text_content("#score-total") or "").split("/")[0].strip()
