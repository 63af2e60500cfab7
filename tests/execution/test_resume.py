"""Resuming an interrupted session: the answers kept, the rest asked, one journal."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hriplan.execution.journal import Journal
from hriplan.execution.replay import replay_journal
from hriplan.execution.resume import ResumeError, resume_simulated
from hriplan.execution.session import prepare, run_simulated


def _cut_after_answers(source: Path, target: Path, answers: int) -> list[dict[str, object]]:
    """Copy ``source`` up to and including its ``answers``-th answer record (a kill)."""
    kept, seen = [], 0
    for line in source.read_text(encoding="utf-8").splitlines():
        record = json.loads(line)
        kept.append(line)
        if record["type"] == "answer":
            seen += 1
            if seen == answers:
                break
    target.write_text("\n".join(kept) + "\n", encoding="utf-8")
    return [json.loads(line) for line in kept if json.loads(line)["type"] == "answer"]


@pytest.mark.parametrize("task", ["barthel", "gds15"])
def test_a_session_killed_after_four_answers_resumes_and_finishes(
    task: str, tmp_path: Path
) -> None:
    prepared = prepare(task, "en")
    full = tmp_path / "full.jsonl"
    journal = Journal(full)
    complete = run_simulated(prepared, seed=5, journal=journal)
    journal.close()
    cut = tmp_path / "cut.jsonl"
    kept = _cut_after_answers(full, cut, 4)
    assert len(kept) == 4

    outcome = resume_simulated(cut)

    assert outcome.finish.outcome.startswith("completed")
    # the four answers given before the kill are the session's first four, unchanged
    first = [(a.component, a.act, a.value, a.attempt) for a in outcome.answers[:4]]
    assert first == [(a["component"], a["act"], a["value"], a["attempt"]) for a in kept]
    # and every item is answered or accounted for, as in an uninterrupted session
    assert {a.component for a in outcome.answers} == {a.component for a in complete.answers}
    assert outcome.scores is not None
    records = [json.loads(line) for line in cut.read_text(encoding="utf-8").splitlines()]
    assert [r["type"] for r in records].count("resume") == 1
    assert records[-1]["type"] == "end"
    # the resumed journal replays as one session
    report = replay_journal(cut)
    assert report.ok, report.summary()
    assert report.ended


def test_a_complete_session_is_not_resumed(tmp_path: Path) -> None:
    path = tmp_path / "done.jsonl"
    journal = Journal(path)
    run_simulated(prepare("getupgo", "en"), seed=1, journal=journal)
    journal.close()
    with pytest.raises(ResumeError, match="nothing to resume"):
        resume_simulated(path)


def _cut_journal(tmp_path: Path, task: str = "gds15", answers: int = 4) -> tuple[Path, list]:
    full = tmp_path / "full.jsonl"
    journal = Journal(full)
    run_simulated(prepare(task, "en"), seed=5, journal=journal)
    journal.close()
    cut = tmp_path / "cut.jsonl"
    return cut, _cut_after_answers(full, cut, answers)


def test_a_real_time_back_end_resumes_through_the_same_restore(tmp_path: Path) -> None:
    """The console robot (a person typing) answers the rest of a session cut short."""
    import asyncio
    import io

    from hriplan.execution.resume import resume_on_backend
    from hriplan.robots.console import ConsoleRobot

    cut, kept = _cut_journal(tmp_path)
    printed: list[str] = []
    robot = ConsoleRobot(io.StringIO("1\n" * 30), printed.append, listen_timeout_s=5.0)
    outcome = asyncio.run(resume_on_backend(cut, robot))

    assert outcome.finish.outcome.startswith("completed")
    first = [(a.component, a.value, a.attempt) for a in outcome.answers[:4]]
    assert first == [(a["component"], a["value"], a["attempt"]) for a in kept]
    later = [a.component for a in outcome.answers[4:] if a.value is not None]
    assert len(later) == len(set(later))  # each item after the resume answered once
    assert not set(later) & {a["component"] for a in kept if a["value"] is not None}
    records = [json.loads(line) for line in cut.read_text(encoding="utf-8").splitlines()]
    resume = [r for r in records if r["type"] == "resume"]
    assert len(resume) == 1 and resume[0]["robot"] == "console"
    assert resume[0]["answers_kept"] == 4
    report = replay_journal(cut)
    assert report.ok and report.ended, report.summary()


def test_a_line_torn_by_the_kill_is_cut_before_the_journal_goes_on(tmp_path: Path) -> None:
    cut, _kept = _cut_journal(tmp_path, "getupgo", 2)
    with cut.open("a", encoding="utf-8") as file:
        file.write('{"type":"percepts","items":[{"ty')  # the kill hit mid-write
    outcome = resume_simulated(cut)
    assert outcome.finish.outcome.startswith("completed")
    report = replay_journal(cut)  # a torn line left in the middle would not even read
    assert report.ok and report.ended, report.summary()


def test_a_missing_journal_and_a_changed_task_are_refused(tmp_path: Path) -> None:
    from hriplan.errors import JournalError
    from hriplan.execution.resume import restore_for_resume

    with pytest.raises(JournalError, match="no journal at"):
        restore_for_resume(tmp_path / "absent.jsonl")
    task = tmp_path / "mini.yaml"
    task.write_text(
        (Path(__file__).parent / "data" / "mini.yaml").read_text(encoding="utf-8"),
        encoding="utf-8",
    )
    full = tmp_path / "mini.jsonl"
    journal = Journal(full)
    run_simulated(prepare(str(task), "en"), seed=2, journal=journal)
    journal.close()
    cut = tmp_path / "mini-cut.jsonl"
    _cut_after_answers(full, cut, 2)
    before = cut.read_bytes()
    text = task.read_text(encoding="utf-8")
    changed = text.replace("Can you walk alone?", "Can you still walk alone?")
    assert changed != text
    task.write_text(changed, encoding="utf-8")  # the task file was edited since
    with pytest.raises(ResumeError, match="does not replay") as refused:
        resume_simulated(cut)
    assert "task file or the planner changed" in str(refused.value)
    assert cut.read_bytes() == before  # refused: the journal is untouched


def test_hriplan_resume_with_the_console_robot(tmp_path: Path) -> None:
    """``hriplan resume JOURNAL --robot console``: a person types the rest of the answers."""
    import subprocess
    import sys

    cut, _kept = _cut_journal(tmp_path, "getupgo", 2)
    resumed = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "resume", str(cut), "--robot", "console",
         "--listen-timeout", "5"],
        input="\n" * 20, capture_output=True, text=True, timeout=120,
    )
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert "completed" in resumed.stdout
    report = replay_journal(cut)
    assert report.ok and report.ended, report.summary()
    refused = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "resume", str(cut), "--robot", "console"],
        capture_output=True, text=True, timeout=120,
    )
    assert refused.returncode != 0
    assert "nothing to resume" in refused.stdout + refused.stderr
    assert "Traceback" not in refused.stdout + refused.stderr


DATED_TASK = """\
id: dated
title: A mood item, then the year
languages: [en]
components:
  - id: mood
    acts:
      - ask: How is your mood, from one to five?
        answer: {type: number, min: 1, max: 5}
  - id: year
    acts:
      - ask: What year is it now?
        answer: {type: year, correct: {today: year}, points: 1}
"""


def test_answers_after_a_later_resume_are_judged_by_the_resumption_date(
    tmp_path: Path,
) -> None:
    """A session started in 2020 and resumed today: the year asked after the resume is
    right if it is this year, and the journal still replays (its resume record keeps the
    date the answers after it were judged by)."""
    import asyncio
    import datetime as dt
    import io

    from hriplan.execution.resume import resume_on_backend
    from hriplan.robots.console import ConsoleRobot

    task = tmp_path / "dated.yaml"
    task.write_text(DATED_TASK, encoding="utf-8")
    full = tmp_path / "full.jsonl"
    journal = Journal(full)
    run_simulated(prepare(str(task), "en", today=dt.date(2020, 3, 2)), seed=5, journal=journal)
    journal.close()
    cut = tmp_path / "cut.jsonl"
    _cut_after_answers(full, cut, 1)
    this_year = dt.date.today().year
    robot = ConsoleRobot(io.StringIO(f"{this_year}\n" * 5), lambda _: None, listen_timeout_s=5.0)

    outcome = asyncio.run(resume_on_backend(cut, robot))

    years = [a for a in outcome.answers if a.component == "year" and a.value is not None]
    assert years and years[-1].correct is True, years
    records = [json.loads(line) for line in cut.read_text(encoding="utf-8").splitlines()]
    (resume,) = [r for r in records if r["type"] == "resume"]
    assert resume["today"] == dt.date.today().isoformat() and resume["now"]
    report = replay_journal(cut)
    assert report.ok and report.ended, report.summary()
