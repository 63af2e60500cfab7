"""Replay a session journal: feed its percepts back and check the same session comes out.

The journal holds every percept batch the monitor saw, in order (with the cause
when an event interrupted the step, and the percepts of every hold); the executor is
deterministic given them, so a replay re-runs the executor (planning included)
on the recorded percepts, with no robot at all, and checks that every
dispatched step, every robot command and every judged answer is the same. This
works for any back end (simulator, console, tablet, ROS 2) and for a journal
cut short by a crash (SIGKILL): the replay checks the part that was written.
"""

from __future__ import annotations

import datetime as dt
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import UnionType
from typing import Any, Union, get_args, get_origin, get_type_hints

from hriplan.errors import JournalError
from hriplan.execution.executor import (
    Decision,
    Dispatch,
    Finish,
    Hold,
    Interrupt,
    Limits,
    SessionCore,
)
from hriplan.execution.journal import JournalContents, MemoryJournal, read_journal
from hriplan.execution.session import (
    PreparedTask,
    judge_by_clock,
    new_core,
    prepare,
    prepare_compiled,
    score,
)
from hriplan.planner.api import Planner
from hriplan.planner.backends import get_planner
from hriplan.robots.base import Percept, is_event, malformed_field, percept_from_dict

_VOLATILE = {"type", "at"}


@dataclass(slots=True)
class ReplayReport:
    """What a replay found."""

    path: Path
    task: str
    seed: int | None
    ended: bool
    torn_tail: bool
    steps_recorded: int
    steps_replayed: int
    answers_recorded: int
    answers_replayed: int
    mismatches: list[str] = field(default_factory=list)
    outcome_recorded: str | None = None
    outcome_replayed: str | None = None

    @property
    def ok(self) -> bool:
        return not self.mismatches

    def summary(self) -> str:
        state = "complete session" if self.ended else "journal cut short (no end record)"
        verdict = "same result" if self.ok else f"{len(self.mismatches)} mismatch(es)"
        lines = [
            f"{self.path}: {self.task} seed {self.seed} — {state}",
            f"  steps: {self.steps_replayed}/{self.steps_recorded} replayed; "
            f"answers: {self.answers_replayed} replayed, {self.answers_recorded} recorded",
        ]
        if self.outcome_recorded is not None:
            lines.append(
                f"  outcome: recorded {self.outcome_recorded}, replayed {self.outcome_replayed}"
            )
        lines.append(f"  verdict: {verdict}")
        lines.extend(f"  - {m}" for m in self.mismatches[:10])
        return "\n".join(lines)


def _clean(record: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in record.items() if k not in _VOLATILE}


@dataclass(slots=True)
class Restored:
    """A session re-run from its journal: the core in the state the journal left it in,
    and the decision it had reached (a ``Dispatch`` to send again when the journal was
    cut after it, a ``Hold``, or the ``Finish`` of a complete session)."""

    contents: JournalContents
    prepared: PreparedTask
    planner: Planner
    core: SessionCore
    decision: Decision
    memory: MemoryJournal
    report: ReplayReport


def restore_journal(
    path: str | os.PathLike[str], planner: Planner | None = None, *, task: str | None = None
) -> Restored:
    """Re-run the session of the journal at ``path`` on its recorded percepts (no robot);
    ``task`` is the task file to load instead of the one the header names (the web app
    keeps each session's task text in its database)."""
    contents = read_journal(path)
    header = contents.header
    named, lang, today, place, limits, planner_timeout_s = _session_fields(contents)
    task = task or named
    planner_name = str(header.get("planner") or "builtin")
    if planner is None:
        planner = get_planner(planner_name if planner_name != "cmd" else "builtin")
    prepared = prepare(task, lang, planner, today=today, place=place, now=_recorded_clock(contents))
    adapted = header.get("adaptation")
    if isinstance(adapted, dict):  # the session ran adapted to its patient: compile it so
        prepared = _adapted(prepared, adapted, planner, f"{path}: the header's adaptation")
    memory = MemoryJournal()
    core = new_core(
        prepared,
        planner,
        journal=memory,
        limits=limits,
        planner_timeout_s=planner_timeout_s,
    )
    report = ReplayReport(
        path=Path(path),
        task=task,
        seed=header.get("seed") if isinstance(header.get("seed"), int) else None,
        ended=contents.ended,
        torn_tail=contents.torn_tail,
        steps_recorded=len(contents.of_type("action")),
        steps_replayed=0,
        answers_recorded=len(contents.answers),
        answers_replayed=0,
    )
    decision = _rerun(contents, core, report)
    return Restored(contents, prepared, planner, core, decision, memory, report)


def _adapted(
    base: PreparedTask, data: dict[str, Any], planner: Planner, source: str
) -> PreparedTask:
    """``base`` compiled again with the recorded adaptation (``prepare`` plus the
    adaptation, as ``hriplan.adaptation.session.prepare_adapted`` does for a new session)."""
    import time

    from hriplan.adaptation.settings import Adaptation
    from hriplan.model.compiler import compile_task

    adaptation = Adaptation.from_dict(data, source)
    if adaptation.is_empty:
        return base
    return prepare_compiled(
        compile_task(base.compiled.task, base.lang, adaptation=adaptation),
        name=base.name, lang=base.lang, planner=planner, today=base.today, place=base.place,
        now=base.now, clock=base.now, planner_timeout_s=5.0, started=time.perf_counter(),
    )  # fmt: skip


def replay_journal(path: str | os.PathLike[str], planner: Planner | None = None) -> ReplayReport:
    """Re-run the session of the journal at ``path`` and check the same session comes out."""
    restored = restore_journal(path, planner)
    contents, prepared, core, decision, memory, report = (
        restored.contents,
        restored.prepared,
        restored.core,
        restored.decision,
        restored.memory,
        restored.report,
    )
    recorded_answers = [_clean(a) for a in contents.answers]
    replayed_answers = [_clean(a) for a in memory.records if a.get("type") == "answer"]
    report.answers_replayed = len(replayed_answers)
    common = min(len(replayed_answers), len(recorded_answers))
    for position in range(common):
        if replayed_answers[position] != recorded_answers[position]:
            report.mismatches.append(
                f"answer {position}: replayed {replayed_answers[position]}, "
                f"recorded {recorded_answers[position]}"
            )
            break
    if len(replayed_answers) < len(recorded_answers) and not report.mismatches:
        report.mismatches.append(
            f"only {len(replayed_answers)} of {len(recorded_answers)} answers replayed"
        )
    if contents.ended:
        end = contents.records[-1]
        report.outcome_recorded = str(end.get("outcome"))
        report.outcome_replayed = decision.outcome if isinstance(decision, Finish) else None
        if report.outcome_replayed != report.outcome_recorded:
            report.mismatches.append(
                f"outcome: replayed {report.outcome_replayed}, recorded {report.outcome_recorded}"
            )
        recorded_scores = end.get("scores")
        if recorded_scores is not None:
            replayed_scores = score(prepared, core.answers)
            if _jsonish(replayed_scores) != _jsonish(recorded_scores):
                report.mismatches.append("scores differ")
    return report


def _rerun(contents: JournalContents, core: SessionCore, report: ReplayReport) -> Decision:
    """Feed the journal's percept batches and holds to a fresh core, checking each
    dispatched step and its commands against the record; the decision reached."""
    decision = core.begin()
    holds = contents.of_type("held")
    actions = contents.of_type("action")
    batches = contents.of_type("percepts")
    clocks = _resume_clocks(contents)
    position = {id(record): line for line, record in enumerate(contents.records)}
    index = 0
    held = 0
    while isinstance(decision, Dispatch | Hold):
        if isinstance(decision, Hold):
            if held >= len(holds):
                break  # killed while holding
            record = holds[held]
            held += 1
            items = _percepts(contents, record)
            decision = core.release(items, timed_out=bool(record.get("timed_out")))
            continue
        if index >= len(actions):
            break
        recorded = actions[index]
        if str(decision.step) != recorded.get("step"):
            report.mismatches.append(
                f"step {index}: replayed {decision.step}, recorded {recorded.get('step')}"
            )
            break
        commands = [command.to_dict() for command in decision.commands]
        if commands != recorded.get("commands"):
            report.mismatches.append(f"step {index} {decision.step}: robot commands differ")
            break
        report.steps_replayed += 1
        if index >= len(batches):
            break  # killed after dispatching, before the percepts were written
        batch = batches[index]
        while clocks and clocks[0][0] < position[id(batch)]:
            _, today, now = clocks.pop(0)  # resumed later: judged by the resumption's clock
            judge_by_clock(core, today, now)
        percepts = _percepts(contents, batch)
        _feed_events(core, decision, percepts)
        interrupted = batch.get("interrupted")
        decision = core.advance(
            percepts, interrupted=str(interrupted) if interrupted is not None else None
        )
        index += 1
    return decision


def _resume_clocks(contents: JournalContents) -> list[tuple[int, dt.date, dt.time]]:
    """(record position, date, clock) of each real-time resumption, in journal order."""
    clocks = []
    for line, record in enumerate(contents.records):
        if record.get("type") != "resume" or not record.get("today"):
            continue
        try:
            today = dt.date.fromisoformat(str(record["today"]))
            now = dt.time.fromisoformat(str(record.get("now") or "00:00"))
        except ValueError:
            raise _bad(contents, record, "a resume record's date or clock is malformed") from None
        clocks.append((line, today, now))
    return clocks


def _bad(contents: JournalContents, record: dict[str, Any], message: str) -> JournalError:
    return JournalError(
        message,
        file=str(contents.path) if contents.path else None,
        line=contents.line_of(record),
        hint="the journal was edited or corrupted; replay needs the record as hriplan wrote it",
    )


def _session_fields(
    contents: JournalContents,
) -> tuple[str, str, dt.date | None, dict[str, str] | None, Limits | None, float]:
    """What the session record says about the session, checked (a journal may be edited)."""
    header = contents.header
    task, lang = header.get("task"), header.get("lang") or "en"
    if not isinstance(task, str) or not task:
        raise _bad(contents, header, "the session record names no task")
    if not isinstance(lang, str):
        raise _bad(contents, header, f"the session record's language is {lang!r}")
    today = None
    if header.get("today"):
        try:
            today = dt.date.fromisoformat(str(header["today"]))
        except ValueError:
            raise _bad(contents, header, f"'today' is not a date: {header['today']!r}") from None
    place = header.get("place") or None
    if place is not None and not (
        isinstance(place, dict) and all(isinstance(v, str) for v in place.values())
    ):
        raise _bad(contents, header, "'place' is not a mapping of texts")
    limits = None
    if header.get("limits"):
        given = header["limits"]
        kinds = {item.name: item.type for item in fields(Limits)}
        names = set(kinds)
        if not (
            isinstance(given, dict)
            and set(given) <= names
            and all(_is_bound(value, str(kinds[name])) for name, value in given.items())
        ):
            wanted = (
                f"'limits' is not a mapping of {', '.join(sorted(names))} to whole numbers "
                "(counts) or seconds (holds)"
            )
            raise _bad(contents, header, wanted)
        limits = Limits(**given)
    timeout = header.get("planner_timeout_s") or 5.0
    if not _is_number(timeout) or not 0 < timeout < 1e6:
        raise _bad(contents, header, f"'planner_timeout_s' is not a number of seconds: {timeout!r}")
    return task, lang, today, place, limits, float(timeout)


def _recorded_clock(contents: JournalContents) -> dt.time | None:
    """The session clock time-of-day answers were judged by (journals before it: None)."""
    header = contents.header
    if not header.get("now"):
        return None
    try:
        return dt.time.fromisoformat(str(header["now"]))
    except ValueError:
        raise _bad(contents, header, f"'now' is not a time of day: {header['now']!r}") from None


def _percepts(contents: JournalContents, batch: dict[str, Any]) -> list[Percept]:
    """A recorded percept batch as percepts; a field of the wrong type is an error."""
    items = batch.get("items")
    if not isinstance(items, list) or not all(isinstance(item, dict) for item in items):
        raise _bad(contents, batch, "a percepts record without a list of percepts")
    percepts = []
    for item in items:
        percept = percept_from_dict(item)
        wrong = malformed_field(item)
        if wrong is not None:
            raise _bad(contents, batch, f"percept {item.get('type')!r}: {wrong[0]} is {wrong[1]!r}")
        hints = _percept_fields(type(percept))
        for name, expected in hints.items():
            value = getattr(percept, name)
            if not _fits(value, expected):
                raise _bad(contents, batch, f"percept {percept.kind!r}: {name} is {value!r}")
        percepts.append(percept)
    return percepts


_FIELD_TYPES: dict[str, dict[str, Any]] = {}


def _percept_fields(cls: type[Percept]) -> dict[str, Any]:
    """The annotated type of each field of a percept class (resolved once per class)."""
    known = _FIELD_TYPES.get(cls.__qualname__)
    if known is None:
        hints = get_type_hints(cls)
        known = _FIELD_TYPES[cls.__qualname__] = {
            item.name: hints[item.name] for item in fields(cls)
        }
    return known


def _fits(value: Any, expected: Any) -> bool:
    """Whether ``value`` has the (simple) annotated type of a percept field."""
    origin = get_origin(expected)
    if origin is UnionType or origin is Union:
        return any(_fits(value, option) for option in get_args(expected))
    if expected is type(None):
        return value is None
    if origin is tuple:
        (item_type, *_rest) = get_args(expected)
        return isinstance(value, tuple) and all(_fits(item, item_type) for item in value)
    if expected is float:
        return _is_number(value)
    if expected is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, expected) if isinstance(expected, type) else True


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and value == value


def _is_bound(value: Any, annotation: str) -> bool:
    """A bound of ``Limits``: a count (``int`` fields) or seconds (``float`` fields)."""
    if annotation == "float":
        return _is_number(value) and 0 <= value < 1e9
    return _is_count(value)


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < 10**9


def _feed_events(core: SessionCore, decision: Dispatch, percepts: list[Percept]) -> None:
    """Hand the batch's events to the core as the driver did while the step ran: each
    with the command then in progress (the first whose end is not yet in the batch),
    until one interrupted it — so the cancels get the same ids as in the session."""
    commands = decision.commands
    running = 0
    for percept in percepts:
        if not is_event(percept):
            if running < len(commands) and percept.command_id == commands[running].id:
                running += 1
            continue
        command = commands[running] if running < len(commands) else None
        if isinstance(core.during(percept, command), Interrupt):
            return


def _jsonish(value: Any) -> Any:
    import json

    return json.loads(json.dumps(value, default=str))
