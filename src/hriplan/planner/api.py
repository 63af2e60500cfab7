"""What every planner back end promises: ``solve(domain, problem, timeout) -> PlanResult``."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from hriplan.pddl.model import Domain, Problem


class PlanStatus(enum.Enum):
    """How a planning attempt ended. Exit codes of ``hriplan plan`` follow ``exit_code``."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    UNSUPPORTED = "unsupported"
    ERROR = "error"

    @property
    def exit_code(self) -> int:
        return _EXIT_CODES[self]


_EXIT_CODES = {
    PlanStatus.SOLVED: 0,
    PlanStatus.ERROR: 2,
    PlanStatus.UNSOLVABLE: 3,
    PlanStatus.TIMEOUT: 4,
    PlanStatus.UNSUPPORTED: 5,
}


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One ground action of a plan: lower-case name and object arguments."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


Plan = tuple[PlanStep, ...]


@dataclass(frozen=True, slots=True)
class PlanStats:
    """Per-phase wall-clock seconds (``parse``, ``ground``, ``search``…) and counts."""

    times: Mapping[str, float] = field(default_factory=dict)
    counts: Mapping[str, int] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        return sum(self.times.values())


@dataclass(frozen=True, slots=True)
class PlanResult:
    status: PlanStatus
    plan: Plan | None = None
    stats: PlanStats = field(default_factory=PlanStats)
    planner: str = ""
    message: str = ""

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED


@runtime_checkable
class Planner(Protocol):
    """A planning back end. ``solve`` never raises for a planning outcome; it reports it."""

    name: str

    def solve(
        self, domain: Domain, problem: Problem, timeout: float | None = None
    ) -> PlanResult: ...


def format_plan(plan: Plan) -> str:
    """IPC plan text: one ``(action arg …)`` per line."""
    return "".join(f"{step}\n" for step in plan)
