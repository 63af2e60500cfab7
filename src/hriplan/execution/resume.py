"""Resume an interrupted session from its journal.

A session cut short (the process killed, the robot handed over) keeps every record it
wrote. The executor is deterministic given its percepts, so re-running the journal
(:func:`hriplan.execution.replay.restore_journal`) restores exactly the state the session
had reached: the answers given, the component reached, the external facts, the plan. The
session then goes on from there — the act that was running when it stopped is sent again,
the planner plans from the restored state — and every new record is appended to the same
journal after a ``resume`` record, so the journal still replays as one session.

One restore step serves every runner: :func:`restore_for_resume` re-runs and checks the
journal, :func:`continue_journal` reopens it for appending and hands the core its sink.
The simulated patient (:func:`resume_simulated`), the real-time back ends
(:func:`resume_on_backend`: console, voice, ROS 2, NAOqi) and the web app's tablet
(``hriplan.web.runner``) only differ in the robot they drive the rest with.
"""

from __future__ import annotations

import datetime as dt
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from hriplan.errors import JournalError
from hriplan.execution.drivers import DriveResult, run_realtime, run_virtual
from hriplan.execution.executor import Decision, Dispatch, Finish, SessionCore
from hriplan.execution.journal import Journal, JournalSink, TeeJournal, now_stamp
from hriplan.execution.replay import Restored, restore_journal
from hriplan.execution.session import (
    PreparedTask,
    SessionOutcome,
    end_record,
    judge_by_clock,
    outcome_of,
    simulated_robot,
)
from hriplan.planner.api import Planner
from hriplan.robots.base import RobotBackend, SessionInfo

__all__ = [
    "ResumeError",
    "ResumePoint",
    "Resumption",
    "can_resume",
    "continue_journal",
    "restore_for_resume",
    "resume_on_backend",
    "resume_simulated",
]

SinkT = TypeVar("SinkT", bound=JournalSink)


class ResumeError(JournalError):
    """The journal cannot be resumed (finished, mismatched, or unreadable)."""


@dataclass(frozen=True, slots=True)
class ResumePoint:
    """Where a journal stops: answers kept, actions done, the reached component."""

    answers: int
    actions: int
    component: str | None


def can_resume(restored: Restored) -> ResumePoint:
    """Check that ``restored`` is a session that stopped early; raise ``ResumeError`` if not."""
    path = str(restored.report.path)
    if restored.contents.ended:
        raise ResumeError(
            "the session is complete: there is nothing to resume",
            file=path,
            hint="hriplan replay checks a complete journal",
        )
    if restored.report.mismatches:
        raise ResumeError(
            "the journal does not replay: " + restored.report.mismatches[0],
            file=path,
            hint="the task file or the planner changed since the session ran",
        )
    if isinstance(restored.decision, Finish):
        raise ResumeError("the session had already ended (no end record written)", file=path)
    answers = restored.core.answers
    return ResumePoint(
        answers=len(answers),
        actions=len(restored.contents.of_type("action")),
        component=answers[-1].component if answers else None,
    )


@dataclass(frozen=True, slots=True)
class Resumption:
    """A journal re-run and checked: the core in the state the session reached, and the
    decision to go on with (the step that was running, sent again, or a hold)."""

    path: Path
    restored: Restored
    point: ResumePoint

    @property
    def prepared(self) -> PreparedTask:
        return self.restored.prepared

    @property
    def core(self) -> SessionCore:
        return self.restored.core

    @property
    def decision(self) -> Decision:
        return self.restored.decision

    @property
    def header(self) -> dict[str, Any]:
        return self.restored.contents.header

    @property
    def session_id(self) -> str:
        return str(self.header.get("session_id") or "resumed")

    @property
    def records_kept(self) -> int:
        """How many records the journal holds (a torn last line not counted)."""
        return len(self.restored.contents.records)


def restore_for_resume(
    path: str | os.PathLike[str], planner: Planner | None = None, *, task: str | None = None
) -> Resumption:
    """Re-run the journal at ``path`` and check it can be resumed (``ResumeError`` if it
    is complete or does not replay; ``JournalError`` if it is missing or unreadable);
    ``task``: the task file, if not the one the journal names."""
    restored = restore_journal(path, planner, task=task)
    return Resumption(Path(path), restored, can_resume(restored))


def continue_journal(
    resumption: Resumption,
    open_journal: Callable[[Path], SinkT],
    *,
    robot: str,
    seed: int | None = None,
    wall_clock: bool = False,
) -> SinkT:
    """Reopen the journal for the rest of the session: the sink ``open_journal`` makes of
    its path gets a ``resume`` record, then every record the core writes from now on.

    A line the kill tore in half is cut off first (appending to it would corrupt the
    record that follows); the action record of a step cut before it was written is
    added, so the journal keeps one action record per step (replay relies on it).

    ``wall_clock`` (a real-time resume): the answers from here on are judged by today's
    date and the wall clock, which the ``resume`` record keeps for replay; a simulated
    resume goes on in the session's own virtual time.
    """
    _seal_tail(resumption)
    journal = open_journal(resumption.path)
    point = resumption.point
    record: dict[str, Any] = {
        "type": "resume",
        "answers_kept": point.answers,
        "actions_kept": point.actions,
        "component": point.component,
        "robot": robot,
        "seed": seed,
        "at": now_stamp(),
    }
    if wall_clock:
        moment = dt.datetime.now()
        record["today"] = moment.date().isoformat()
        record["now"] = moment.time().isoformat(timespec="minutes")
        judge_by_clock(resumption.core, moment.date(), None)
    journal.write(record)
    decision = resumption.decision
    if isinstance(decision, Dispatch) and point.actions <= decision.index:
        journal.write(_action_record(resumption.restored, decision.index))
    resumption.core.journal = journal
    return journal


def resume_simulated(
    path: str | os.PathLike[str],
    *,
    seed: int | None = None,
    planner: Planner | None = None,
) -> SessionOutcome:
    """Resume the journal at ``path`` with the simulated patient, appending to it."""
    started = time.perf_counter()
    resumption = restore_for_resume(path, planner)
    prepared = resumption.prepared
    seed = seed if seed is not None else int(resumption.header.get("seed") or 0) + 1
    journal = continue_journal(resumption, Journal, robot="sim", seed=seed)
    try:
        robot = simulated_robot(prepared, seed, prepared.errors)
        robot.connect(_info(resumption))
        drive = run_virtual(resumption.core, robot, start=resumption.decision)
        return _ended(resumption, drive, journal, seed=seed, started=started)
    finally:
        journal.close()


async def resume_on_backend(
    path: str | os.PathLike[str],
    backend: RobotBackend,
    *,
    planner: Planner | None = None,
    sinks: Iterable[JournalSink] = (),
) -> SessionOutcome:
    """Resume the journal at ``path`` with a real-time back end (console, voice, ROS 2,
    NAOqi), appending to it; ``sinks`` also see every new record (a live view).

    ``RobotError`` from ``connect`` (robot absent) propagates before the journal is touched.
    """
    started = time.perf_counter()
    resumption = restore_for_resume(path, planner)
    await backend.connect(_info(resumption))
    extra = tuple(sinks)
    journal = continue_journal(
        resumption,
        lambda where: TeeJournal(Journal(where), *extra),
        robot=getattr(backend, "name", type(backend).__name__),
        wall_clock=True,
    )
    try:
        try:
            drive = await run_realtime(resumption.core, backend, start=resumption.decision)
        finally:
            await backend.close()
        return _ended(resumption, drive, journal, seed=None, started=started)
    finally:
        journal.close()


def _ended(
    resumption: Resumption,
    drive: DriveResult,
    journal: JournalSink,
    *,
    seed: int | None,
    started: float,
) -> SessionOutcome:
    """The resumed session's outcome, its ``end`` record written to ``journal``."""
    outcome = outcome_of(
        resumption.prepared,
        resumption.core,
        drive,
        session_id=resumption.session_id,
        seed=seed,
        started=started,
    )
    journal.write(end_record(outcome))
    return outcome


def _info(resumption: Resumption) -> SessionInfo:
    prepared = resumption.prepared
    return SessionInfo(session_id=resumption.session_id, task=prepared.name, lang=prepared.lang)


def _seal_tail(resumption: Resumption) -> None:
    """Make the journal file end at a record boundary before anything is appended."""
    path = resumption.path
    try:
        with path.open("r+b") as file:
            data = file.read()
            if not data or data.endswith(b"\n"):
                return
            if resumption.restored.contents.torn_tail:
                file.truncate(data.rfind(b"\n") + 1)  # the torn line was never a record
            else:
                file.write(b"\n")  # a whole record whose newline the kill cut off
    except OSError as error:
        raise ResumeError(
            f"the journal cannot be reopened: {error.strerror or error}", file=str(path)
        ) from None


def _action_record(restored: Restored, index: int) -> dict[str, Any]:
    for record in reversed(restored.memory.records):
        if record.get("type") == "action" and record.get("index") == index:
            return dict(record)
    raise ResumeError(
        f"the re-run wrote no record of action {index}", file=str(restored.report.path)
    )
