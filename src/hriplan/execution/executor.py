"""The executor and monitor: a step machine that owns the plan and the sensed state.

The paper's loop (§2.2, Figure 2) as a step function with no I/O of its own:

* ``begin()`` plans from the initial state and returns the first ``Decision``;
* ``advance(percepts)`` takes the percepts the robot sent while the last
  dispatched step ran, builds the sensed state (the step's effects applied,
  then external facts overwritten by the converter), compares it with the
  state the plan expected, replans from the sensed state when they differ (the
  cause is recorded), and returns the next ``Decision``.

A ``Decision`` is ``Dispatch`` (a plan step and the robot commands that realise
it) or ``Finish`` (the goal is reached, or a safe stop with its last words to
the robot). The drivers (``hriplan.execution.drivers``) move commands and
percepts between this machine and a robot, in virtual or real time.

Safety: the planner failing or timing out, a plan that does not validate, a
next step that is not applicable even after replanning, too many actions, too
many replans, behaviours that keep failing — each ends in ``Finish`` with
outcome ``handed_over``: the robot tells the patient and calls the supervisor.
Nothing here raises for a robot's or a planner's misbehaviour.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from hriplan.execution.journal import JournalSink, NullJournal
from hriplan.execution.replanning import PlanningEpisode, Replanner
from hriplan.execution.world import Sensed, World
from hriplan.planner.api import Plan, PlanResult, PlanStatus, PlanStep
from hriplan.planner.task import State
from hriplan.robots.base import Command, Percept

# --------------------------------------------------------------------- outcomes

COMPLETED = "completed"
COMPLETED_SUPERVISOR = "completed_supervisor"
HANDED_OVER = "handed_over"


@dataclass(frozen=True, slots=True)
class Dispatch:
    """Execute plan step ``step`` (session action number ``index``) by sending ``commands``."""

    index: int
    step: PlanStep
    commands: tuple[Command, ...]


@dataclass(frozen=True, slots=True)
class Finish:
    """The session is over. ``commands`` are last words to send (a safe stop's)."""

    outcome: str
    reason: str
    commands: tuple[Command, ...] = ()

    @property
    def handed_over(self) -> bool:
        return self.outcome == HANDED_OVER


Decision = Dispatch | Finish


@dataclass(frozen=True, slots=True)
class AnswerRecord:
    """An answer as the session judged it (one per response received or failed)."""

    component: str
    act: str
    value: Any
    raw: str = ""
    plausible: bool | None = None
    correct: bool | None = None
    attempt: int = 1
    channel: str = ""
    extra: tuple[tuple[str, Any], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "component": self.component,
            "act": self.act,
            "value": self.value,
            "raw": self.raw,
            "plausible": self.plausible,
            "correct": self.correct,
            "attempt": self.attempt,
            "channel": self.channel,
        }
        data.update(dict(self.extra))
        return data


@dataclass(frozen=True, slots=True)
class Sensing:
    """What the converter made of a step's percepts."""

    sensed: Sensed = field(default_factory=Sensed)
    causes: tuple[str, ...] = ()  # events worth a replan even if the facts agree
    answers: tuple[AnswerRecord, ...] = ()
    ignored: tuple[str, ...] = ()  # percepts logged and ignored (unknown, stale)
    behavior_failed: bool = False
    fatal: str | None = None  # the robot cannot go on (non-recoverable fault)


class Converter(Protocol):
    """Maps plan steps to robot commands and percepts to external facts."""

    def commands(
        self, step: PlanStep, state: State, next_id: Callable[[], int]
    ) -> tuple[Command, ...]: ...

    def sense(self, step: PlanStep, state: State, percepts: Sequence[Percept]) -> Sensing: ...

    def safe_stop_commands(
        self, reason: str, next_id: Callable[[], int]
    ) -> tuple[Command, ...]: ...


@dataclass(frozen=True, slots=True)
class Limits:
    """Bounds that guarantee every session ends."""

    max_actions: int = 2000
    max_replans: int = 300
    max_behavior_failures: int = 3
    max_stalled_replans: int = 25  # replans in a row without a step that succeeded


@dataclass(slots=True)
class SessionStats:
    """Counters of one session (Table 4's columns come from here and the driver)."""

    actions: int = 0
    replans: int = 0
    planning: list[PlanningEpisode] = field(default_factory=list)
    ignored_percepts: int = 0
    invalid_plans: int = 0

    @property
    def planning_seconds(self) -> list[float]:
        return [episode.seconds for episode in self.planning]


class SessionCore:
    """The executor + monitor of one session (see the module docstring)."""

    def __init__(
        self,
        world: World,
        converter: Converter,
        replanner: Replanner,
        *,
        limits: Limits | None = None,
        journal: JournalSink | None = None,
        clock: Callable[[], float] = time.time,
        initial_plan: Plan | None = None,
        plan_observer: Callable[[State, Plan, str], None] | None = None,
    ) -> None:
        self.world = world
        self.converter = converter
        self.replanner = replanner
        self.limits = limits or Limits()
        self.journal: JournalSink = journal if journal is not None else NullJournal()
        self._journaling = not isinstance(self.journal, NullJournal)  # skip building records
        self.clock = clock
        self.initial_plan = initial_plan  # a plan from the initial state computed before
        self.plan_observer = plan_observer  # told of every plan adopted, with its state
        self.state: State = world.initial_state
        self.plan: Plan = ()
        self.position = 0
        self.stats = SessionStats()
        self.answers: list[AnswerRecord] = []
        self.executed: list[PlanStep] = []
        self.finish: Finish | None = None
        self._pending: PlanStep | None = None
        self._ids = itertools.count(1)
        self._behavior_failures = 0
        self._stalled = 0

    # ---------------------------------------------------------------- public

    def next_command_id(self) -> int:
        return next(self._ids)

    def begin(self) -> Decision:
        """Plan from the initial state; the first decision."""
        return self._decide("initial plan")

    def advance(self, percepts: Sequence[Percept]) -> Decision:
        """Percepts of the last dispatched step in; the next decision out."""
        if self.finish is not None:
            return self.finish
        step = self._pending
        if step is None:
            return self._stop("advance() called with no step in progress")
        self._pending = None
        if self._journaling:
            self.journal.write(
                {
                    "type": "percepts",
                    "action_index": self.stats.actions - 1,
                    "items": [p.to_dict() for p in percepts],
                    "at": self.clock(),
                }
            )
        expected = self.world.apply(self.state, step)
        sensing = self.converter.sense(step, expected, percepts)
        for answer in sensing.answers:
            self.answers.append(answer)
            if self._journaling:
                self.journal.write({"type": "answer", **answer.to_dict(), "at": self.clock()})
        self.stats.ignored_percepts += len(sensing.ignored)
        sensed = self.world.overwrite(expected, sensing.sensed)
        self.state = sensed
        self.executed.append(step)
        if sensing.fatal is not None:
            return self._stop(f"robot cannot go on: {sensing.fatal}")
        if sensing.behavior_failed:
            self._behavior_failures += 1
            if self._behavior_failures >= self.limits.max_behavior_failures:
                return self._stop(f"behaviour failed {self._behavior_failures} times in a row")
        differences = self.world.differences(expected, sensed)
        if not differences and not sensing.causes:
            self._stalled = 0
            self._behavior_failures = 0
            return self._decide(None)
        cause = "; ".join([*sensing.causes, *differences]) or "sensed state differs"
        return self._decide(cause)

    def idle(self) -> None:
        """Work that can wait until the robot is busy (called by the drivers after a command
        is sent): get the current plan ready for a fast repair."""
        self.replanner.warm(self.plan)

    def abort(self, reason: str) -> Finish:
        """Stop now (robot unresponsive, disconnected, operator stop): a safe stop."""
        if self.finish is not None:
            return self.finish
        return self._stop(reason)

    # -------------------------------------------------------------- internal

    def _decide(self, replan_cause: str | None) -> Decision:
        if self.world.is_goal(self.state):
            last = self.executed[-1].name if self.executed else ""
            outcome = COMPLETED_SUPERVISOR if "supervisor" in last else COMPLETED
            return self._end(Finish(outcome, "goal reached"))
        if self.stats.actions >= self.limits.max_actions:
            return self._stop(f"action bound reached ({self.limits.max_actions})")
        if replan_cause is None and self.position >= len(self.plan):
            replan_cause = "plan exhausted before the goal"
        if replan_cause is not None:
            problem = self._replan(replan_cause)
            if problem is not None:
                return self._stop(problem)
        step = self.plan[self.position]
        if not self.world.applicable(self.state, step):
            problem = self._replan(f"next step {step} not applicable")
            if problem is not None:
                return self._stop(problem)
            step = self.plan[self.position]
        self.position += 1
        index = self.stats.actions
        self.stats.actions += 1
        commands = self.converter.commands(step, self.state, self.next_command_id)
        self._pending = step
        if self._journaling:
            self.journal.write(
                {
                    "type": "action",
                    "index": index,
                    "step": str(step),
                    "commands": [c.to_dict() for c in commands],
                    "at": self.clock(),
                }
            )
        return Dispatch(index, step, commands)

    def _replan(self, cause: str) -> str | None:
        """Replace the plan by one from the sensed state; a reason to stop, or None."""
        initial = not self.stats.planning
        if not initial:
            self.stats.replans += 1
            self._stalled += 1
            if self.stats.replans > self.limits.max_replans:
                return f"replan bound reached ({self.limits.max_replans})"
            if self._stalled > self.limits.max_stalled_replans:
                return f"{self._stalled} replans in a row without progress"
        if initial and self.initial_plan is not None:
            episode = PlanningEpisode(
                cause,
                PlanResult(PlanStatus.SOLVED, self.initial_plan, planner="cache"),
                0.0,
                "cached",
            )
        else:
            episode = self.replanner.plan(self.state, cause, self.plan)
        self.stats.planning.append(episode)
        result = episode.result
        plan = result.plan if result.solved and result.plan is not None else None
        record: dict[str, Any] = {
            "type": "plan",
            "cause": cause,
            "initial": initial,
            "status": result.status.value,
            "planning_s": round(episode.seconds, 6),
            "length": len(plan) if plan is not None else None,
            "planner": result.planner or self.replanner.name,
            "method": episode.method,
            "at": self.clock(),
        }
        if plan is None:
            record["message"] = result.message
            self.journal.write(record)
            detail = f": {result.message}" if result.message else ""
            return f"planner: {result.status.value} ({cause}){detail}"
        # A repaired plan was executed step by step on the ground task while it was built;
        # a planner's plan (any back end) is checked here before a single step is sent.
        invalid = None if episode.method == "repair" else self.world.check_plan(self.state, plan)
        if invalid is not None:
            self.stats.invalid_plans += 1
            record["invalid"] = invalid
            self.journal.write(record)
            return f"planner returned an invalid plan: {invalid}"
        if not plan:
            self.journal.write(record)
            return "planner returned an empty plan outside the goal"
        self.journal.write(record)
        if self.plan_observer is not None:
            self.plan_observer(self.state, plan, cause)
        self.plan = plan
        self.position = 0
        return None

    def _stop(self, reason: str) -> Finish:
        commands = self.converter.safe_stop_commands(reason, self.next_command_id)
        self.journal.write(
            {
                "type": "safe_stop",
                "reason": reason,
                "commands": [c.to_dict() for c in commands],
                "at": self.clock(),
            }
        )
        return self._end(Finish(HANDED_OVER, reason, commands))

    def _end(self, finish: Finish) -> Finish:
        self.finish = finish
        self._pending = None
        return finish
