"""The session journal: one JSON object per line, flushed and fsynced per record.

A session killed at any instant loses nothing it had already written: each
record is handed to the operating system before the next command goes to the
robot, and fsynced right after (see ``Journal``). A torn last line (the kill
hit mid-write) is dropped by ``read_journal``.

Record types (field ``type``):

``session``   first record: task, lang, seed, planner, robot, config, started_at
``plan``      every (re)plan: cause, status, planning_s, length, at
``action``    every dispatched plan step: index, step, commands (robot commands, JSON), at
``percepts``  one batch of percepts handed to the monitor: action_index, items, at
              (``interrupted``: the cause, when an event cut the step short)
``interrupt`` an event interrupted the running command: cause, percept, cancel, alert
``taken_back`` the interrupted act is taken back (re-run, no attempt counted)
``hold``      the robot waits: cause, until (percept kinds), timeout_s, alert
``held``      the percepts received while holding: cause, items, timed_out
``answer``    an answer as judged: component, act, value, raw, plausible, correct, attempt
``end``       last record: outcome, reason, actions, replans, scores, answers

A simulated patient with hidden traits also stamps ``action`` and ``percepts`` records with
``robot_at``, the virtual clock (``RobotClockJournal``): how long its answers took.
"""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO, Any, Protocol

from hriplan.errors import JournalError
from hriplan.textio import decode_text

JOURNAL_VERSION = 1


class Journal:
    """Append-only JSONL writer.

    Every record is written and flushed to the operating system before ``write``
    returns, so a killed process (SIGKILL) loses nothing already written. Then it is
    fsynced (made safe from a power loss) according to ``sync``:

    * ``"background"`` (default): a helper thread fsyncs as soon as records are
      pending — every record is fsynced, typically within a few milliseconds, and the
      session's response time does not wait for the disk;
    * ``"record"``: fsync inside ``write``, before it returns (strictest, slowest);
    * ``"none"``: never (tests, scratch runs).
    """

    def __init__(self, path: str | os.PathLike[str], *, sync: str = "background") -> None:
        if sync not in {"background", "record", "none"}:
            raise JournalError(
                f"unknown journal sync mode {sync!r}", hint="background, record, none"
            )
        self.path = Path(path)
        self.sync = sync
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[str] | None = self.path.open("a", encoding="utf-8")
        self.records_written = 0
        self.records_synced = 0
        self._pending = threading.Condition()
        self._stopping = False
        self._syncer: threading.Thread | None = None
        if sync == "background":
            self._syncer = threading.Thread(
                target=self._sync_loop, name="journal-fsync", daemon=True
            )
            self._syncer.start()

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one record (flushed before returning; fsynced as ``sync`` says)."""
        if self._file is None:
            raise JournalError(f"journal {self.path} is closed")
        line = json.dumps(record, ensure_ascii=False, separators=(",", ":"), default=str) + "\n"
        with self._pending:
            self._file.write(line)
            self._file.flush()
            self.records_written += 1
            if self.sync == "record":
                os.fsync(self._file.fileno())
                self.records_synced = self.records_written
            elif self.sync == "background":
                self._pending.notify()

    def _sync_loop(self) -> None:
        while True:
            with self._pending:
                while self.records_synced == self.records_written and not self._stopping:
                    self._pending.wait()
                if self._file is None:
                    return
                target = self.records_written
                fileno = self._file.fileno()
                stopping = self._stopping
            os.fsync(fileno)
            with self._pending:
                self.records_synced = max(self.records_synced, target)
                self._pending.notify_all()
                if stopping and self.records_synced == self.records_written:
                    return

    def close(self) -> None:
        """Flush, fsync everything written, close. Idempotent."""
        if self._file is None:
            return
        if self._syncer is not None:
            with self._pending:
                self._stopping = True
                self._pending.notify_all()
            self._syncer.join()
            self._syncer = None
        with self._pending:
            if self.sync != "none" and self.records_synced < self.records_written:
                os.fsync(self._file.fileno())
                self.records_synced = self.records_written
            self._file.close()
            self._file = None

    def __enter__(self) -> Journal:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class MemoryJournal:
    """A journal kept in memory (tests, campaigns); same interface as ``Journal``."""

    def __init__(self) -> None:
        self.records: list[dict[str, Any]] = []

    def write(self, record: Mapping[str, Any]) -> None:
        self.records.append(dict(record))

    def close(self) -> None:
        """Nothing to release."""


class NullJournal:
    """Discards every record (fast simulation campaigns)."""

    def write(self, record: Mapping[str, Any]) -> None:
        """Ignore the record."""

    def close(self) -> None:
        """Nothing to release."""


class JournalSink(Protocol):
    """Anything records can be written to (a file journal, memory, a live display)."""

    def write(self, record: Mapping[str, Any]) -> None: ...

    def close(self) -> None: ...


class RobotClockJournal:
    """Adds the robot's clock (``robot_at``) to ``action`` and ``percepts`` records, so a
    virtual-time session's journal tells how long each listen took (``hriplan.adaptation``
    learns response latencies from it); the wall-clock ``at`` stays as it is."""

    STAMPED = frozenset({"action", "percepts"})

    def __init__(self, sink: JournalSink, clock: Callable[[], float]) -> None:
        self.sink = sink
        self.clock = clock

    def write(self, record: Mapping[str, Any]) -> None:
        if record.get("type") in self.STAMPED:
            record = {**record, "robot_at": round(self.clock(), 3)}
        self.sink.write(record)

    def close(self) -> None:
        self.sink.close()


class TeeJournal:
    """Writes every record to several sinks (the file journal and a live display)."""

    def __init__(self, *sinks: JournalSink) -> None:
        self.sinks = sinks

    def write(self, record: Mapping[str, Any]) -> None:
        for sink in self.sinks:
            sink.write(record)

    def close(self) -> None:
        for sink in self.sinks:
            sink.close()


@dataclass(slots=True)
class JournalContents:
    """A journal read back: its records, and whether the session ended in it."""

    path: Path | None
    records: list[dict[str, Any]] = field(default_factory=list)
    torn_tail: bool = False
    _lines: dict[int, int] = field(default_factory=dict, repr=False)

    def line_of(self, record: Mapping[str, Any]) -> int | None:
        """The line of the file a record was read from (None for one added since)."""
        return self._lines.get(id(record))

    @property
    def header(self) -> dict[str, Any]:
        if not self.records or self.records[0].get("type") != "session":
            raise JournalError(
                "journal does not start with a session record",
                file=str(self.path) if self.path else None,
                line=self.line_of(self.records[0]) if self.records else None,
                hint="is this an hriplan session journal?",
            )
        return self.records[0]

    @property
    def ended(self) -> bool:
        return bool(self.records) and self.records[-1].get("type") == "end"

    def of_type(self, kind: str) -> list[dict[str, Any]]:
        return [record for record in self.records if record.get("type") == kind]

    @property
    def answers(self) -> list[dict[str, Any]]:
        return self.of_type("answer")


def iter_lines(path: Path) -> Iterator[tuple[int, str]]:
    """Numbered lines of a journal file, decoded as UTF-8 (see ``read_journal``)."""
    # Records end at "\n" only: a record's text may hold U+2028 or U+0085, which
    # str.splitlines would also split at.
    parts = _journal_text(path).split("\n")
    lines = [part + "\n" for part in parts[:-1]] + ([parts[-1]] if parts[-1] else [])
    yield from enumerate(lines, start=1)


def _journal_text(path: Path) -> str:
    """The journal's text. A journal is always written as UTF-8, so a bad byte is damage
    (an error naming its line and column) — except in a torn last line, where the kill may
    have cut a multi-byte character in two: that line is kept undecodable, and dropped."""
    try:
        data = path.read_bytes()
    except OSError as error:
        raise JournalError(
            f"cannot read the journal: {error.strerror or error}", file=str(path)
        ) from None
    cut = data.rfind(b"\n") + 1
    body, tail = data[:cut], data[cut:]
    text = decode_text(body, file=str(path), error=JournalError, legacy=False).text
    try:
        return text + tail.decode("utf-8")
    except UnicodeDecodeError:
        return text + "\ufffd"  # not JSON, no newline: read_journal drops it as torn


def read_journal(path: str | os.PathLike[str]) -> JournalContents:
    """Read a journal; a torn final line is dropped, a bad line elsewhere is an error."""
    journal_path = Path(path)
    if not journal_path.is_file():
        raise JournalError(
            f"no journal at {journal_path}", hint="pass the .jsonl file a session wrote"
        )
    contents = JournalContents(path=journal_path)
    lines = list(iter_lines(journal_path))
    for position, (number, line) in enumerate(lines):
        text = line.strip()
        if not text:
            continue
        try:
            record = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as error:
            is_last = position == len(lines) - 1
            if is_last and not line.endswith("\n"):
                contents.torn_tail = True
                break
            detail = error.msg if isinstance(error, json.JSONDecodeError) else "nested too deep"
            raise JournalError(
                f"line is not JSON: {detail}",
                file=str(journal_path),
                line=number,
                column=error.colno if isinstance(error, json.JSONDecodeError) else None,
                hint="the journal was edited or corrupted",
            ) from None
        if not isinstance(record, dict) or "type" not in record:
            raise JournalError(
                "record is not an object with a 'type'", file=str(journal_path), line=number
            )
        contents.records.append(record)
        contents._lines[id(record)] = number
    contents.header  # noqa: B018 - validates the first record
    return contents


def now_stamp() -> float:
    """Wall-clock timestamp used in journal records (seconds since the epoch)."""
    return time.time()
