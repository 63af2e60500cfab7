"""``hriplan run --profile FILE`` adapts the session to a patient's profile (the journal
says how, the plan carries it); ``--no-adapt`` runs exactly today's session for the seed;
``hriplan profile import`` gives a web-console patient the profile."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from hriplan.cli.main import app

REPO = Path(__file__).resolve().parents[2]


def _journal(path: Path) -> tuple[dict[str, Any], list[str]]:
    records = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    steps = [str(r["step"]) for r in records if r.get("type") == "action"]
    return records[0], steps


@pytest.fixture(scope="module")
def hearing_profile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A profile learned from one simulated session of a patient with hearing loss."""
    path = tmp_path_factory.mktemp("profile") / "p-hear.json"
    done = CliRunner().invoke(
        app,
        ["profile", "simulate", str(path), "--task", "barthel", "--hearing", "0.6", "--seed", "0"],
    )
    assert done.exit_code == 0, done.output
    return path


def test_run_adapts_to_a_profile_and_no_adapt_is_todays_session(
    hearing_profile: Path, tmp_path: Path
) -> None:
    runs = {}
    for name, extra in (
        ("adapted", ["--profile", str(hearing_profile)]),
        ("off", ["--profile", str(hearing_profile), "--no-adapt"]),
        ("plain", []),
    ):
        journal = tmp_path / f"{name}.jsonl"
        done = CliRunner().invoke(
            app, ["run", "barthel", "--seed", "4", "--quiet", "--journal", str(journal), *extra]
        )
        assert done.exit_code in (0, 1), done.output
        runs[name] = (done.output, *_journal(journal))
    output, header, steps = runs["adapted"]
    assert "adapted: bathing_a1: touch first" in output and "not understood" in output
    assert header["adaptation"]["acts"]["bathing_a1"]["channel"] == "touch"
    assert any("adapt_bathing_a1" in step for step in steps)
    off_output, off_header, off_steps = runs["off"]
    _, plain_header, plain_steps = runs["plain"]
    assert "adaptation" not in plain_header
    assert "adapted:" not in off_output and "adaptation" not in off_header
    assert off_steps == plain_steps and off_steps != steps
    # the adapted journal replays: the replay compiles the adaptation its header records
    replayed = CliRunner().invoke(app, ["replay", str(tmp_path / "adapted.jsonl")])
    assert replayed.exit_code == 0 and "same result" in replayed.output, replayed.output


def test_a_bad_profile_is_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"version": 99}')
    done = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "run", "barthel", "--no-journal", "-q",
         "--profile", str(bad)],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    assert "not a patient profile" in done.stderr and "Traceback" not in done.stderr


def test_profile_import_gives_a_console_patient_the_profile(
    hearing_profile: Path, tmp_path: Path
) -> None:
    pytest.importorskip("sqlalchemy")
    from hriplan.web.storage import Store

    url = f"sqlite:///{tmp_path / 'web.db'}"
    store = Store(url)
    patient = store.add_patient("P-IMPORT", None)
    store.close()
    done = CliRunner().invoke(
        app, ["profile", "import", str(hearing_profile), "P-IMPORT", "--db", url]
    )
    assert done.exit_code == 0, done.output
    assert "profile of 1 session(s) imported" in done.output
    store = Store(url)
    try:
        profile = store.patient_profile(patient)
        assert profile is not None and profile.patient == "P-IMPORT" and profile.sessions == 1
        entries = store.audit_entries(patient_code="P-IMPORT")
        assert [e.target for e in entries] == ["patient profile imported"]
    finally:
        store.close()
    unknown = CliRunner().invoke(
        app, ["profile", "import", str(hearing_profile), "P-NONE", "--db", url]
    )
    assert unknown.exit_code != 0
