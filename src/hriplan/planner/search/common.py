"""What every search algorithm shares: its result, the deadline, counters, cached evaluations."""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field

from hriplan.planner.heuristic import Evaluation, RelaxedPlanHeuristic
from hriplan.planner.task import GroundTask, State

TIME_CHECK_EVERY = 64


class SearchOutcome(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"


@dataclass(slots=True)
class SearchResult:
    outcome: SearchOutcome
    plan: list[int] | None = None
    """Ground action indices."""
    expanded: int = 0
    evaluated: int = 0
    generated: int = 0
    phase: str = ""
    """Which algorithm found the plan (``ehc``, ``gbfs``: the lazy GBFS, ``wastar``: weighted A*
    after a stalled GBFS) or proved it unsolvable."""
    counts: dict[str, int] = field(default_factory=dict)


class SearchTimeout(Exception):
    """The deadline passed: raised inside an algorithm, turned into a TIMEOUT result."""


class SearchStalled(Exception):
    """Best-first search went too long without progress: the portfolio switches."""


def heuristic_for(task: GroundTask, *, resources: bool = False) -> RelaxedPlanHeuristic:
    """The task's heuristic, built once and kept in ``task.cache`` (replanning reuses it);
    ``resources``: the one that checks the relaxed plan's consumption."""
    key = "relaxed_plan_heuristic_resources" if resources else "relaxed_plan_heuristic"
    cached = task.cache.get(key)
    if isinstance(cached, RelaxedPlanHeuristic):
        return cached
    made = RelaxedPlanHeuristic(task, resources=resources)
    task.cache[key] = made
    return made


class SearchContext:
    """One search of a task: its deadline, counters and the relaxed-plan evaluations so far.

    The algorithms of one search (hill climbing, then best-first search) share it, so a
    state evaluated by one is not evaluated again by the next."""

    def __init__(
        self,
        task: GroundTask,
        deadline: float | None = None,
        heuristic: RelaxedPlanHeuristic | None = None,
    ) -> None:
        self.task = task
        self.deadline = deadline
        self._heuristic = heuristic
        self.evaluations_before = heuristic.evaluations if heuristic is not None else 0
        self.expanded = 0
        self.generated = 0
        self.ticks = 0
        self.cache: dict[State, Evaluation] = {}
        self.goal_mask = task.goal[0].positive_mask if len(task.goal) == 1 else 0
        """Goal facts of a conjunctive goal (for added-goal deletion); 0 for a disjunction."""

    def heuristic(self) -> RelaxedPlanHeuristic:
        """Built on first use: a task solved by forced moves alone never needs it."""
        if self._heuristic is None:
            self._heuristic = heuristic_for(self.task)
            self.evaluations_before = self._heuristic.evaluations
        return self._heuristic

    def check_resources(self) -> None:
        """Switch to the heuristic that checks consumption (:meth:`RelaxedPlanHeuristic.
        _shortfall`) when the task consumes a quantity nothing replenishes: best-first
        search then tells a satellite that wasted its fuel from one that did not (IPC-2002
        satellite instance-2: 67098 evaluations before, 2419 after). Hill climbing keeps
        the plain one, so the tasks it solves (the HRI tasks) keep their plans."""
        current = self.heuristic()
        if current.resources or not current.unreplenished:
            return
        made = heuristic_for(self.task, resources=True)
        self.evaluations_before = made.evaluations - self.evaluations()
        self._heuristic = made
        self.cache = {}

    def evaluations(self) -> int:
        """Relaxed-plan evaluations made by this search."""
        if self._heuristic is None:
            return 0
        return self._heuristic.evaluations - self.evaluations_before

    def tick(self, reserve: float = 0.0) -> None:
        """Raise SearchTimeout (checked every few calls) once the deadline is less than
        ``reserve`` seconds away: the time the caller still needs to give up."""
        self.ticks += 1
        if (
            self.deadline is not None
            and self.ticks % TIME_CHECK_EVERY == 0
            and time.monotonic() + reserve > self.deadline
        ):
            raise SearchTimeout

    def evaluate(self, state: State) -> Evaluation:
        """The relaxed-plan evaluation of ``state`` (cached)."""
        cached = self.cache.get(state)
        if cached is None:
            if self.deadline is not None and time.monotonic() > self.deadline:
                raise SearchTimeout
            cached = self.heuristic().evaluate(state)
            self.cache[state] = cached
        return cached

    def result(self, outcome: SearchOutcome, plan: list[int] | None, phase: str) -> SearchResult:
        return SearchResult(
            outcome,
            plan,
            expanded=self.expanded,
            evaluated=self.evaluations(),
            generated=self.generated,
            phase=phase,
        )


def path_to(parents: dict[State, tuple[State | None, int]], state: State) -> list[int]:
    """The actions from the root of ``parents`` (the state without a parent) to ``state``."""
    steps: list[int] = []
    current: State | None = state
    while current is not None:
        parent, action_index = parents[current]
        if parent is None:
            break
        steps.append(action_index)
        current = parent
    steps.reverse()
    return steps
