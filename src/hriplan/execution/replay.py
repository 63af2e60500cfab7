"""Replay a session journal: feed its percepts back and check the same session comes out.

The journal holds every percept batch the monitor saw, in order; the executor is
deterministic given them, so a replay re-runs the executor (planning included)
on the recorded percepts, with no robot at all, and checks that every
dispatched step, every robot command and every judged answer is the same. This
works for any back end (simulator, console, tablet, ROS 2) and for a journal
cut short by a crash (SIGKILL): the replay checks the part that was written.
"""

from __future__ import annotations

import datetime as dt
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hriplan.execution.executor import Dispatch, Limits
from hriplan.execution.journal import MemoryJournal, read_journal
from hriplan.execution.session import new_core, prepare, score
from hriplan.planner.api import Planner
from hriplan.planner.backends import get_planner
from hriplan.robots.base import percept_from_dict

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


def replay_journal(path: str | os.PathLike[str], planner: Planner | None = None) -> ReplayReport:
    """Re-run the session of the journal at ``path`` on its recorded percepts."""
    contents = read_journal(path)
    header = contents.header
    planner_name = str(header.get("planner") or "builtin")
    if planner is None:
        planner = get_planner(planner_name if planner_name != "cmd" else "builtin")
    today = dt.date.fromisoformat(header["today"]) if header.get("today") else None
    prepared = prepare(
        str(header["task"]),
        str(header.get("lang") or "en"),
        planner,
        today=today,
        place=header.get("place") or None,
    )
    limits = Limits(**header["limits"]) if header.get("limits") else None
    memory = MemoryJournal()
    core = new_core(
        prepared,
        planner,
        journal=memory,
        limits=limits,
        planner_timeout_s=float(header.get("planner_timeout_s") or 5.0),
    )
    actions = contents.of_type("action")
    batches = contents.of_type("percepts")
    recorded_answers = [_clean(a) for a in contents.answers]
    report = ReplayReport(
        path=Path(path),
        task=str(header["task"]),
        seed=header.get("seed"),
        ended=contents.ended,
        torn_tail=contents.torn_tail,
        steps_recorded=len(actions),
        steps_replayed=0,
        answers_recorded=len(recorded_answers),
        answers_replayed=0,
    )
    decision = core.begin()
    index = 0
    while isinstance(decision, Dispatch) and index < len(actions):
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
        percepts = [percept_from_dict(item) for item in batches[index]["items"]]
        decision = core.advance(percepts)
        index += 1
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
        report.outcome_replayed = decision.outcome if not isinstance(decision, Dispatch) else None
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


def _jsonish(value: Any) -> Any:
    import json

    return json.loads(json.dumps(value, default=str))
