"""The session journal: append, fsync, read back, torn tails."""

from __future__ import annotations

from pathlib import Path

import pytest

from hriplan.errors import JournalError
from hriplan.execution.journal import Journal, read_journal


def test_write_and_read_back(tmp_path: Path) -> None:
    path = tmp_path / "j" / "s.jsonl"
    with Journal(path) as journal:
        journal.write({"type": "session", "task": "barthel", "seed": 3})
        journal.write({"type": "answer", "act": "q1_a1", "value": "indep"})
        journal.write({"type": "end", "outcome": "finished"})
    contents = read_journal(path)
    assert contents.header["task"] == "barthel"
    assert contents.ended and not contents.torn_tail
    assert contents.answers == [{"type": "answer", "act": "q1_a1", "value": "indep"}]


def test_torn_last_line_is_dropped(tmp_path: Path) -> None:
    path = tmp_path / "s.jsonl"
    path.write_text('{"type":"session","task":"t"}\n{"type":"answer","val', encoding="utf-8")
    contents = read_journal(path)
    assert contents.torn_tail and not contents.ended
    assert len(contents.records) == 1


def test_corruption_in_the_middle_is_an_error_with_its_line(tmp_path: Path) -> None:
    path = tmp_path / "s.jsonl"
    path.write_text('{"type":"session"}\nnot json\n{"type":"end"}\n', encoding="utf-8")
    with pytest.raises(JournalError) as caught:
        read_journal(path)
    assert caught.value.line == 2


def test_missing_header_and_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "s.jsonl"
    path.write_text('{"type":"answer"}\n', encoding="utf-8")
    with pytest.raises(JournalError, match="session record"):
        read_journal(path)
    with pytest.raises(JournalError, match="no journal"):
        read_journal(tmp_path / "absent.jsonl")
