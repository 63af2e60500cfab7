"""Patient profiles and adaptation in the web app: the profile is stored per patient (SQLite
and PostgreSQL, migration 0005 from empty and from 0004), learned from every web session as
it ends, shown on the patient's page and reset there (access-checked, audited); a patient
with a profile learned from a simulated hearing-loss patient gets an adapted session whose
console page says what was adapted and why, and with the switch off the session is exactly
a no-profile patient's (same problem, same executed steps)."""

from __future__ import annotations

import json
import re
import time
from datetime import timedelta
from functools import cache
from typing import Any

import pytest

pytest.importorskip("sqlalchemy")
pytest.importorskip("alembic")

from sqlalchemy import MetaData, create_engine, insert, text

from hriplan.adaptation.profiles import PatientProfile, kinds_of, listens_of_journal
from hriplan.web import migrations
from hriplan.web.storage import StorageError, Store, utcnow

from .conftest import RunningServer

HEARING_LOSS = 0.6


@cache
def _hearing_loss_run() -> tuple[tuple[dict[str, Any], ...], dict[str, str]]:
    """The journal of one simulated Barthel session of a patient with hearing loss (voice
    fails), and the task's act → answer kind map."""
    from hriplan.adaptation.session import run_patient
    from hriplan.execution.journal import MemoryJournal
    from hriplan.execution.session import prepare
    from hriplan.robots.sim import PatientTraits

    base = prepare("barthel", "en")
    memory = MemoryJournal()
    run_patient(base, seed=0, traits=PatientTraits(hearing=HEARING_LOSS), journal=memory)
    return tuple(memory.records), kinds_of(base.compiled)


def hearing_loss_profile(code: str) -> PatientProfile:
    records, kinds = _hearing_loss_run()
    return PatientProfile(code).learn(listens_of_journal(records, kinds))


def _session(store: Store, patient: int) -> str:
    return store.create_session(
        patient_id=patient,
        clinician_id=None,
        task_name="barthel",
        task_yaml="x",
        language="en",
        pairing_code_hash="c" * 64,
        pairing_expires_at=utcnow() + timedelta(minutes=5),
    )


# ------------------------------------------------------------------ storage


def test_a_profile_is_stored_learned_once_and_reset(db_url: str) -> None:
    store = Store(db_url)
    try:
        patient = store.add_patient("P-STORE", None)
        assert store.patient_profile(patient) is None
        learned = hearing_loss_profile("P-STORE")
        store.save_profile(patient, learned)
        assert store.patient_profile(patient) == learned  # every count and rate round-trips
        assert store.profile_sessions([patient]) == {patient: 1}

        session_id = _session(store, patient)
        records, kinds = _hearing_loss_run()
        for seq, record in enumerate(records, start=1):
            store.add_journal(session_id, seq, str(record["type"]), record)

        def learn(profile: PatientProfile, got: Any) -> PatientProfile:
            return profile.learn(listens_of_journal(got, kinds))

        after = store.learn_session(session_id, learn)
        assert after is not None and after.sessions == 2
        assert after.overall.listens == 2 * learned.overall.listens
        assert store.learn_session(session_id, learn) is None  # nothing is learned twice
        row = store.session_row(session_id)
        assert row is not None and row.profile_seq == len(records)

        assert store.reset_profile(patient) == 2
        reset = store.patient_profile(patient)
        assert reset == PatientProfile("P-STORE")
        assert store.profile_sessions([patient]) == {}
        assert store.learn_session(session_id, learn) is None  # reset forgets, for good

        with store.engine.begin() as connection:
            connection.execute(text("UPDATE patient_profiles SET profile_json = '[1]'"))
        with pytest.raises(StorageError) as unreadable:
            store.patient_profile(patient)
        assert "unreadable" in str(unreadable.value) and "reset" in str(unreadable.value)
        assert store.reset_profile(patient) == 0  # the reset is the way out
        assert store.patient_profile(patient) == PatientProfile("P-STORE")
        with pytest.raises(StorageError):
            store.save_profile(10_000, learned)
    finally:
        store.close()


def test_migration_0005_from_0004_keeps_the_data_and_adds_profiles(db_url: str) -> None:
    engine = create_engine(db_url)
    migrations.upgrade(engine, "0004")
    assert migrations.current(engine) == "0004"
    tables = MetaData()
    tables.reflect(engine)
    assert "patient_profiles" not in tables.tables
    now = utcnow()
    with engine.begin() as connection:
        connection.execute(
            insert(tables.tables["patients"]).values(
                id=1, code="P-0004", created_at=now, clinician_id=None
            )
        )
        connection.execute(
            insert(tables.tables["sessions"]).values(
                id="s-0004",
                patient_id=1,
                task_name="barthel",
                task_yaml="x",
                language="en",
                status="finished",
                created_at=now,
                result_json=json.dumps({"total": 90}),
            )
        )
    engine.dispose()

    store = Store(db_url)  # upgrades to the head
    try:
        assert migrations.current(store.engine) == migrations.head() == "0005"
        view = store.session_view("s-0004")
        assert view is not None and view.result == {"total": 90} and view.adaptation is None
        row = store.session_row("s-0004")
        assert row is not None and row.profile_seq is None
        assert store.patient_profile(1) is None
        store.save_profile(1, hearing_loss_profile("P-0004"))
        assert store.profile_sessions([1]) == {1: 1}
    finally:
        store.close()


# ------------------------------------------------------------------ the web app


def _page(server: RunningServer, client: Any, path: str) -> str:
    response = client.get(path)
    assert response.status_code == 200, response.text
    return str(response.text)


def _with_profile(server: RunningServer, code: str) -> int:
    from .tablet_player import signed_in

    client, token = signed_in(server)
    client.post("/patients", data={"code": code, "csrf_token": token})
    patient = server.store.patient_id(code)
    assert patient is not None
    server.store.save_profile(patient, hearing_loss_profile(code))
    return int(patient)


def _play(server: RunningServer, code: str, form: dict[str, str] | None) -> tuple[Any, Any]:
    """A four-question session of ``code`` played to its end: (the session, its live object)."""
    from .tablet_player import Player, paired_session

    session = paired_session(server, code, form=form)
    live = server.app.state.manager.get(session.session_id)
    with session.connect() as socket:
        playing = Player(socket)
        session.start()
        playing.play_to_end()
    assert session.wait_final() == "finished"
    return session, live


def _learned(server: RunningServer, patient: int, sessions: int) -> PatientProfile:
    """The patient's profile once it holds ``sessions`` sessions (a session is learned just
    after its final status is stored)."""
    deadline = time.monotonic() + 20
    while True:
        profile = server.store.patient_profile(patient)
        if profile is not None and profile.sessions >= sessions:
            return profile
        assert time.monotonic() < deadline, f"not learned: {profile}"
        time.sleep(0.05)


def _steps(server: RunningServer, session_id: str) -> list[str]:
    return [str(e.payload["step"]) for e in server.store.journal(session_id, kinds=["action"])]


ON = {"adapt_shown": "1", "adapt": "on"}
OFF = {"adapt_shown": "1"}


def test_an_adapted_session_shows_what_was_adapted_and_why(shared_server: RunningServer) -> None:
    patient = _with_profile(shared_server, "P-HEARING")
    session, live = _play(shared_server, "P-HEARING", ON)
    page = _page(shared_server, session.client, f"/sessions/{session.session_id}")
    lines = re.findall(r'<li class="adaptation-line">(.*?)</li>', page, re.S)
    assert lines, page
    assert lines[0].startswith(
        "Adapted: q1, q2, q3, q4: the tablet&#39;s buttons first, louder voice (volume ×1.4)"
    )
    assert "<em>because</em> option questions not understood" in lines[0]
    # the stored record, and the model: the plan ran the adapt behaviour of every item
    view = shared_server.store.session_view(session.session_id)
    assert view is not None and view.adaptation is not None and view.adaptation["applied"]
    assert sorted(view.adaptation["adaptation"]["acts"]) == ["q1_a1", "q2_a1", "q3_a1", "q4_a1"]
    steps = _steps(shared_server, session.session_id)
    assert sum("adapt_q" in step for step in steps) == 4, steps
    header = shared_server.store.journal(session.session_id, kinds=["session"])[0].payload
    assert header["adaptation"]["acts"]["q1_a1"]["channel"] == "touch"
    assert "adapt_q1_a1" in live.compiled.problem_text()
    assert any(e["text"].startswith("adapted: q1, q2, q3, q4: ") for e in live.timeline)
    # the session ended: its four answered questions are in the profile now
    profile = _learned(shared_server, patient, 2)
    assert profile.sessions == 2
    assert profile.channel("touch").n > hearing_loss_profile("x").channel("touch").n
    # the record page: the rates with their ranges, and what the next session would adapt
    record = _page(shared_server, session.client, "/patients/P-HEARING")
    assert "Learned from <strong>2</strong> sessions" in record
    assert re.search(r'data-rate="not_understood"[^>]*>\d+%', record)
    assert 'data-task="four-questions"' in record and "<em>because</em>" in record


def test_with_the_switch_off_the_session_is_todays(shared_server: RunningServer) -> None:
    _with_profile(shared_server, "P-SWITCHED")
    off, off_live = _play(shared_server, "P-SWITCHED", OFF)
    plain, plain_live = _play(shared_server, "P-PLAIN", None)  # no profile at all
    _, on_live = _play(shared_server, "P-SWITCHED", ON)
    assert off_live.compiled.problem_text() == plain_live.compiled.problem_text()
    assert off_live.compiled is plain_live.compiled  # the same prepared task, unadapted
    assert _steps(shared_server, off.session_id) == _steps(shared_server, plain.session_id)
    assert on_live.compiled.problem_text() != plain_live.compiled.problem_text()  # (can fail)
    header = shared_server.store.journal(off.session_id, kinds=["session"])[0].payload
    assert "adaptation" not in header
    page = _page(shared_server, off.client, f"/sessions/{off.session_id}")
    assert "Not adapted: adaptation switched off for this session." in page
    assert "adaptation-line" not in page
    view = shared_server.store.session_view(off.session_id)
    assert view is not None and view.adaptation is not None
    assert view.adaptation["requested"] is False and view.adaptation["applied"] is False
    plain_page = _page(shared_server, plain.client, f"/sessions/{plain.session_id}")
    assert "Not adapted: no profile yet" in plain_page


def test_the_reset_is_permission_checked_and_audited(shared_server: RunningServer) -> None:
    from hriplan.web import auth

    from .tablet_player import csrf_of, signed_in

    patient = _with_profile(shared_server, "P-RESET")
    store = shared_server.store
    other = ("dr-reset-other", "the other clinician's password")
    if store.clinician_by_name(other[0]) is None:
        store.add_clinician(other[0], auth.hash_password(other[1]), is_admin=False)
    import httpx

    stranger = httpx.Client(base_url=shared_server.base_url, follow_redirects=False, timeout=30)
    login = csrf_of(stranger.get("/login").text)
    stranger.post("/login", data={"username": other[0], "password": other[1], "csrf_token": login})
    token = csrf_of(stranger.get("/console").text)
    refused = stranger.post("/patients/P-RESET/profile/reset", data={"csrf_token": token})
    assert refused.status_code == 403
    assert store.patient_profile(patient) is not None and store.profile_sessions([patient])

    client, token = signed_in(shared_server)
    page = _page(shared_server, client, "/patients/P-RESET")
    assert 'id="profile-reset"' in page and "Learned from <strong>1</strong> session." in page
    no_token = client.post("/patients/P-RESET/profile/reset", data={})
    assert no_token.status_code == 403  # CSRF-checked
    done = client.post("/patients/P-RESET/profile/reset", data={"csrf_token": token})
    assert done.status_code == 303
    assert store.profile_sessions([patient]) == {}
    assert "No profile yet" in _page(shared_server, client, "/patients/P-RESET")
    entries = store.audit_entries(patient_code="P-RESET")
    outcomes = [
        (e.username, e.outcome, e.detail) for e in entries if e.target == "patient profile reset"
    ]
    assert ("dr-test", "ok", "forgot 1 session(s)") in outcomes
    assert any(user == other[0] and outcome == "refused" for user, outcome, _ in outcomes)


def test_a_stopped_session_is_learned_too(shared_server: RunningServer) -> None:
    from .tablet_player import Player, paired_session

    session = paired_session(shared_server, "P-STOPPED", form=OFF)
    with session.connect() as socket:
        playing = Player(socket)
        session.start()
        while not playing.answers:  # one question answered, then the clinician stops
            playing.step()
        stopped = session.client.post(
            f"/api/sessions/{session.session_id}/stop", headers={"x-csrf-token": session.csrf}
        )
        assert stopped.status_code == 200, stopped.text
    assert session.wait_final() == "stopped"
    patient = shared_server.store.patient_id("P-STOPPED")
    assert patient is not None
    profile = _learned(shared_server, patient, 1)
    assert profile.sessions == 1 and 1 <= profile.overall.listens < 4


def test_sessions_a_server_stop_interrupted_are_learned_at_start(tmp_path: Any) -> None:
    from hriplan.web import catalog
    from hriplan.web.config import WebConfig

    from .conftest import start_server

    data = tmp_path / "data"
    data.mkdir()
    url = WebConfig(data_dir=data).database_url
    store = Store(url)
    patient = store.add_patient("P-CUT", None)
    session_id = store.create_session(
        patient_id=patient,
        clinician_id=None,
        task_name="barthel",
        task_yaml=catalog.task_text(store, "barthel"),
        language="en",
        pairing_code_hash="d" * 64,
        pairing_expires_at=utcnow() + timedelta(minutes=5),
    )
    store.set_status(session_id, "running")
    records, _kinds = _hearing_loss_run()
    for seq, record in enumerate(records[: len(records) // 2], start=1):
        store.add_journal(session_id, seq, str(record["type"]), record)
    store.close()  # the server "died" with the session running

    server = start_server(data, db_url=url)
    try:
        view = server.store.session_view(session_id)
        assert view is not None and view.status == "interrupted"
        profile = server.store.patient_profile(patient)
        assert profile is not None and profile.sessions == 1 and profile.overall.listens > 0
    finally:
        server.stop()
