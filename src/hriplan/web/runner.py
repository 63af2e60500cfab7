"""Runs one web session through the real-time executor (``hriplan.execution``).

The executor's journal is teed: every record goes to the session's JSON-lines
file (fsynced, as everywhere) *and* to the database, and updates the console's
live view. Pausing is an event like the others: ``SessionControl.pause`` hands a
``Paused`` percept to the driver, which cancels the command in progress (the
question and its timer are held, no attempt is counted) and holds until the
``Resumed`` percept of ``resume`` — which also ends a hold for the stop button
or a low battery. Stopping makes every further send fail, so the driver ends
the session with its safe stop.
"""

from __future__ import annotations

import asyncio
import dataclasses
import hashlib
import logging
import os
import threading
import time
from collections.abc import Awaitable, Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hriplan.errors import HriplanError, RobotError
from hriplan.execution.journal import Journal
from hriplan.robots.base import Command, Paused, Percept, Resumed, RobotBackend, SessionInfo

if TYPE_CHECKING:
    from hriplan.execution.executor import Decision
    from hriplan.execution.resume import Resumption
    from hriplan.web.config import WebConfig
    from hriplan.web.live import LiveSession
    from hriplan.web.storage import SessionRow

log = logging.getLogger("hriplan.web.runner")

PLANNER_TIMEOUT_S = 5.0

#: Executor outcome → the status the console shows.
STATUS_OF_OUTCOME: Mapping[str, str] = {
    "completed": "finished",
    "completed_supervisor": "supervisor",
    "handed_over": "supervisor",
}


class SessionControl:
    """Pause / resume / stop of one session: pause and resume become percepts the
    driver receives (through ``ControlledBackend.receive``); stop fails every send."""

    def __init__(self) -> None:
        self._running = asyncio.Event()
        self._running.set()
        self.stopped = False
        self.stop_reason: str | None = None
        self._events: list[Percept] = []
        self._signal = asyncio.Event()

    @property
    def paused(self) -> bool:
        return not self._running.is_set()

    def pause(self) -> None:
        self._running.clear()
        self._post(Paused())

    def resume(self) -> None:
        self._running.set()
        self._post(Resumed())

    def stop(self, reason: str) -> None:
        self.stopped = True
        self.stop_reason = reason
        self._running.set()
        self._signal.set()  # a driver waiting (a hold, a question) hears it at once

    async def wait_running(self) -> None:
        await self._running.wait()

    def _post(self, percept: Percept) -> None:
        self._events.append(percept)
        self._signal.set()

    def poll(self) -> Percept | None:
        """The oldest control percept not yet received, if any."""
        if not self._events:
            if not self.stopped:
                self._signal.clear()
            return None
        return self._events.pop(0)

    async def wait_event(self) -> None:
        """Return once a control percept is waiting."""
        await self._signal.wait()


class ControlledBackend:
    """A ``RobotBackend`` wrapper that merges the clinician's pause / resume into the
    robot's percepts; once the session is stopped every send and receive fails, so
    the driver ends it with its safe stop at once."""

    def __init__(self, inner: RobotBackend, control: SessionControl) -> None:
        self.inner = inner
        self.control = control
        self.name = inner.name
        self._inner_next: asyncio.Future[Percept] | None = None

    async def connect(self, session: SessionInfo) -> None:
        await self.inner.connect(session)

    async def send(self, command: Command) -> None:
        if self.control.stopped:
            raise RobotError(f"session stopped: {self.control.stop_reason}")
        await self.inner.send(command)

    async def receive(self) -> Percept:
        """The robot's next percept or the clinician's, whichever comes first. The robot's
        pending receive survives a timeout of the caller (no percept is lost)."""
        while True:
            queued = self.control.poll()
            if queued is not None:
                return queued
            if self.control.stopped and not (self._inner_next and self._inner_next.done()):
                # the clinician's stop: the driver ends the session now (safe stop),
                # also while it holds for a resume that will not come
                raise RobotError(f"session stopped: {self.control.stop_reason}")
            if self._inner_next is None:
                self._inner_next = asyncio.ensure_future(self.inner.receive())
            inner: asyncio.Future[Any] = self._inner_next
            waiter: asyncio.Future[Any] = asyncio.ensure_future(self.control.wait_event())
            try:
                await asyncio.wait({inner, waiter}, return_when=asyncio.FIRST_COMPLETED)
            finally:
                waiter.cancel()
            if self._inner_next.done():
                future, self._inner_next = self._inner_next, None
                return future.result()

    async def close(self) -> None:
        if self._inner_next is not None:
            self._inner_next.cancel()
            self._inner_next = None
        await self.inner.close()


#: Seconds the group fsync waits for records to gather (bounds a power cut's loss).
SYNC_INTERVAL_S = 0.1


class JournalSyncer:
    """One thread that fsyncs the journal files of every web session, in groups.

    Each record is written and flushed to the operating system before ``write``
    returns (a SIGKILL loses nothing); making it safe from a power cut as well is
    this thread's job: it wakes when a journal has unsynced records, waits
    ``interval_s`` for more to gather, and fsyncs each changed file once. Fifty
    sessions then share one thread and a few fsyncs a second, instead of fifty
    threads that each wake (and take the interpreter lock) for every record.
    """

    def __init__(self, interval_s: float = SYNC_INTERVAL_S) -> None:
        self.interval_s = interval_s
        self._dirty: set[TeeJournal] = set()
        self._condition = threading.Condition()
        self._thread: threading.Thread | None = None

    def mark(self, journal: TeeJournal) -> None:
        with self._condition:
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._run, name="journal-group-fsync", daemon=True
                )
                self._thread.start()
            if not self._dirty:
                self._condition.notify()
            self._dirty.add(journal)

    def _run(self) -> None:
        while True:
            with self._condition:
                while not self._dirty:
                    self._condition.wait()
            time.sleep(self.interval_s)  # let the records of this burst gather
            with self._condition:
                dirty, self._dirty = self._dirty, set()
            for journal in dirty:
                journal.sync_now()


_SYNCER = JournalSyncer()


class CommittedPercepts:
    """A ``RobotBackend`` wrapper that hands on a percept only once ``committed`` (the web
    session's answers reaching the database) has returned: the executor never acts on
    an answer, nor sends the command that acknowledges it, before it is stored."""

    def __init__(self, inner: RobotBackend, committed: Callable[[], Awaitable[None]]) -> None:
        self.inner = inner
        self.name = inner.name
        self._committed = committed

    async def connect(self, session: SessionInfo) -> None:
        await self.inner.connect(session)

    async def send(self, command: Command) -> None:
        await self.inner.send(command)

    async def receive(self) -> Percept:
        percept = await self.inner.receive()
        await self._committed()
        return percept

    async def close(self) -> None:
        await self.inner.close()


class TeeJournal(Journal):
    """The session's journal file, with each record also handed to the live session.

    A record is in the file (flushed to the operating system) before ``write`` returns
    and before the live session copies it to the database (a queued group commit,
    ``Store.add_journal``); the shared ``JournalSyncer`` fsyncs it within about
    ``SYNC_INTERVAL_S``, and ``close`` fsyncs whatever is left.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        live: LiveSession,
        *,
        syncer: JournalSyncer | None = None,
    ) -> None:
        super().__init__(path, sync="none")
        self.live = live
        self._group = syncer or _SYNCER

    def write(self, record: Mapping[str, Any]) -> None:
        super().write(record)
        self._group.mark(self)
        self.live.on_journal(record)

    def sync_now(self) -> None:
        """Fsync the records written so far (the group syncer's thread calls this)."""
        with self._pending:
            if self._file is None or self.records_synced >= self.records_written:
                return
            target = self.records_written
            fileno = self._file.fileno()
        try:  # outside the lock: ``write`` must never wait for the disk
            os.fsync(fileno)
        except OSError:  # closed meanwhile: ``close`` synced it
            return
        with self._pending:
            self.records_synced = max(self.records_synced, target)

    def close(self) -> None:
        with self._pending:
            if self._file is not None and self.records_synced < self.records_written:
                os.fsync(self._file.fileno())
                self.records_synced = self.records_written
        super().close()


@dataclass(frozen=True, slots=True)
class Outcome:
    """How a web session ended: status for the console, reason, and the scored result."""

    status: str
    reason: str | None
    result: Mapping[str, Any] | None


def _prepare_cached(manager_cache: dict[str, Any], path: str, lang: str) -> Any:
    """Compile, ground and plan a task once per (text, language); sessions share it."""
    from hriplan.execution.session import prepare

    key = f"{path}|{lang}"
    prepared = manager_cache.get(key)
    if prepared is None:
        prepared = prepare(path, lang)
        manager_cache[key] = prepared
    return prepared


def task_file_for(live: LiveSession) -> str:
    """The session's task text as a file (its name is the content's digest)."""
    return task_file(live.manager.config, live.task_name, live.task_yaml)


def task_file(config: WebConfig, task_name: str, task_yaml: str) -> str:
    """A session's task text as a file in the data directory, named by its digest."""
    digest = hashlib.sha256(task_yaml.encode()).hexdigest()[:16]
    folder = config.data_dir / "tasks"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{task_name}-{digest}.yaml"
    if not path.exists():
        path.write_text(task_yaml, encoding="utf-8")
    return str(path)


def journal_path(config: WebConfig, session_id: str) -> Path:
    """The JSON-lines journal file of a web session."""
    return config.journal_dir / f"{session_id}.jsonl"


def restore_interrupted(config: WebConfig, session: SessionRow) -> Resumption:
    """The state an interrupted web session reached, re-run from its journal (with the task
    text the database keeps); ``ResumeError`` naming the cause when it cannot resume."""
    from hriplan.execution.resume import ResumeError, restore_for_resume

    path = journal_path(config, session.id)
    if not path.is_file():
        raise ResumeError(
            "the session's journal is missing: there is no state to resume from",
            file=str(path),
            hint="a session interrupted before it started has none: start a new one; "
            "otherwise restore the data directory's journals/ folder",
        )
    task = task_file(config, session.task_name, session.task_yaml)
    try:
        return restore_for_resume(path, task=task)
    except HriplanError:
        raise
    except Exception as error:  # a bug while re-running must refuse clearly, not 500
        log.exception("session %s: the journal could not be re-run", session.id)
        raise ResumeError(
            f"the journal could not be re-run ({type(error).__name__}: {error})",
            file=str(path),
        ) from None


async def run_session(live: LiveSession) -> Outcome:
    """Run ``live`` to its end with the real-time driver and the tablet as the robot."""
    from hriplan.execution.drivers import run_realtime
    from hriplan.execution.resume import continue_journal
    from hriplan.execution.session import (
        default_limits,
        end_record,
        new_core,
        outcome_of,
        session_header,
    )
    from hriplan.planner.backends import get_planner

    config = live.manager.config
    backend = ControlledBackend(
        CommittedPercepts(live.backend, live.answers_committed), live.control
    )
    resumption = live.resumption
    start: Decision | None = None
    started = time.perf_counter()
    if resumption is not None:
        # An interrupted session goes on: the core as the journal left it, the same file.
        prepared = resumption.prepared
        await backend.connect(
            SessionInfo(session_id=live.session_id, task=live.task_name, lang=live.language)
        )
        journal = continue_journal(
            resumption,
            lambda where: TeeJournal(where, live),
            robot=backend.name,
            wall_clock=True,
        )
        core, start = resumption.core, resumption.decision
    else:
        path = task_file_for(live)
        prepared = await asyncio.to_thread(
            _prepare_cached, live.manager.prepared_cache, path, live.language
        )
        planner = get_planner("builtin")
        if live.adaptation is not None:  # the patient's adaptation, expressed in the model
            from hriplan.adaptation.session import prepare_adapted

            prepared = await asyncio.to_thread(
                prepare_adapted,
                prepared,
                live.adaptation,
                planner,
                planner_timeout_s=PLANNER_TIMEOUT_S,
            )
        limits = default_limits(prepared)
        journal = TeeJournal(journal_path(config, live.session_id), live)
    try:
        if resumption is None:
            await backend.connect(
                SessionInfo(session_id=live.session_id, task=live.task_name, lang=live.language)
            )
            journal.write(
                session_header(
                    prepared,
                    session_id=live.session_id,
                    seed=None,
                    planner=planner.name,
                    robot=backend.name,
                    errors=None,
                    limits=limits,
                    planner_timeout_s=PLANNER_TIMEOUT_S,
                )
                | live.adaptation_header
            )
            core = new_core(
                prepared,
                planner,
                journal=journal,
                limits=limits,
                planner_timeout_s=PLANNER_TIMEOUT_S,
            )
        live.core = core
        live.compiled = prepared.compiled
        drive = await run_realtime(core, backend, start=start)
        live.manager.metrics.record_responses(drive.response_ms)
        # The journal keeps the executor's score as it is (a replay compares it); the
        # result page reads the normalised one.
        outcome = dataclasses.replace(
            outcome_of(
                prepared, core, drive, session_id=live.session_id, seed=None, started=started
            ),
            task=live.task_name,
        )
        journal.write(end_record(outcome))
    finally:
        journal.close()
    result = result_of(
        dataclasses.replace(outcome, scores=normalized_scores(outcome.scores)), prepared
    )
    status = STATUS_OF_OUTCOME.get(drive.finish.outcome, "supervisor")
    return Outcome(status=status, reason=drive.finish.reason, result=result)


def closed_result(config: WebConfig, session: SessionRow, reason: str) -> dict[str, Any] | None:
    """The partial result of an interrupted session closed as incomplete: its answers as
    the executor judged them (re-run from the journal), scored, the band provisional only;
    ``None`` if the journal is missing or does not replay (the caller scores the stored
    answers instead)."""
    from hriplan.execution.drivers import DriveResult
    from hriplan.execution.executor import Finish
    from hriplan.execution.replay import restore_journal
    from hriplan.execution.session import outcome_of

    path = journal_path(config, session.id)
    if not path.is_file():
        return None
    try:
        restored = restore_journal(
            path, task=task_file(config, session.task_name, session.task_yaml)
        )
    except Exception as error:  # the stored answers still give a partial total
        log.warning(
            "session %s: journal not re-run for its partial score (%s)",
            session.id,
            type(error).__name__,
        )
        return None
    if restored.report.mismatches:
        return None
    drive = DriveResult(finish=Finish("interrupted", reason))
    outcome = outcome_of(
        restored.prepared,
        restored.core,
        drive,
        session_id=session.id,
        seed=None,
        started=time.perf_counter(),
    )
    outcome.scores = normalized_scores(outcome.scores)
    result = result_of(outcome, restored.prepared)
    # Closed before the end: never a result, however many items were answered.
    result["provisional_band"] = result["band"] or result["provisional_band"]
    result["band"] = None
    result["complete"] = False
    return result


def result_of(outcome: Any, prepared: Any) -> dict[str, Any]:
    """What the result page shows: total, band, points per item, and how the session ran."""
    scores: Mapping[str, Any] = outcome.scores or {}
    # Incomplete (an item unanswered, or a safe stop): the total is partial, and the band
    # only provisional; the items missing are named by component.
    complete = bool(scores.get("complete", False)) and outcome.finish.outcome != "handed_over"
    band = _label(scores.get("band"))
    missing = list(dict.fromkeys(str(act).split(".")[0] for act in scores.get("unanswered") or ()))
    result: dict[str, Any] = {
        "outcome": outcome.finish.outcome,
        "reason": outcome.finish.reason,
        "actions": outcome.stats.actions,
        "replans": outcome.stats.replans,
        "nominal_plan_length": prepared.nominal_length,
        "scores": dict(scores),
        "total": scores.get("total"),
        "max_total": scores.get("max_total", scores.get("max")),
        "band": band if complete else None,
        "provisional_band": None if complete else band,
        "complete": complete,
        "missing": missing,
        "items": _item_points(scores.get("items")),
    }
    return result


def _label(band: Any) -> str | None:
    if band is None:
        return None
    if isinstance(band, Mapping):
        for key in ("label", "name", "text"):
            if key in band:
                return str(band[key])
    return str(band)


def _item_points(items: Any) -> dict[str, Any]:
    """Points per component from the scorer's ``items`` (a mapping or a list of records)."""
    if isinstance(items, Mapping):
        return {
            str(key): (value.get("points") if isinstance(value, Mapping) else value)
            for key, value in items.items()
        }
    points: dict[str, Any] = {}
    if isinstance(items, list | tuple):
        for item in items:
            if isinstance(item, Mapping):
                key = item.get("component") or item.get("id") or item.get("item")
                value = item.get("points", item.get("score"))
                if key is not None and isinstance(value, int | float):
                    # A component with several scored acts (MMSE-like) adds them up.
                    total = float(points.get(str(key)) or 0) + float(value)
                    points[str(key)] = _plain_number(total)
    return points


def normalized_scores(scores: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """The executor's score report (``hriplan.execution.session.score``) as the result page
    reads it: whole numbers without ``.0``, ``max_total``, and ``complete``."""
    if scores is None:
        return None
    data = dict(scores)
    if "total" in data:
        data["total"] = _plain_number(data.get("total"))
        data["max_total"] = _plain_number(data.get("max"))
        data["complete"] = not data.get("unanswered")
    return data


def _plain_number(value: float | None) -> float | int | None:
    if value is None:
        return None
    return int(value) if float(value).is_integer() else value
