"""Planning and replanning from a sensed state, with any planner back end.

The built-in planner solves straight from a new initial state of the same
grounded task (no re-parsing, no regrounding); any other back end (ENHSP, an
external command) gets a PDDL problem whose ``:init`` is the sensed state.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

from hriplan.execution.world import World
from hriplan.pddl.model import Domain, FluentRef, NumericInit, Problem
from hriplan.planner.api import Planner, PlanResult, PlanStats, PlanStatus
from hriplan.planner.builtin import BuiltinPlanner, solve_task
from hriplan.planner.task import State


@dataclass(frozen=True, slots=True)
class PlanningEpisode:
    """One call to the planner: why, how long (wall clock) and what came out."""

    cause: str
    result: PlanResult
    seconds: float


def problem_from_state(problem: Problem, world: World, state: State) -> Problem:
    """``problem`` with ``:init`` replaced by ``state`` (static facts and fluents kept)."""
    task = world.task
    atoms = tuple(dict.fromkeys([*task.true_atoms(state), *sorted(task.static_atoms, key=str)]))
    current: dict[FluentRef, float] = {init.fluent: init.value for init in problem.init_numeric}
    for index, fluent in enumerate(task.variables):
        current[fluent] = state.values[index]
    numeric = tuple(NumericInit(fluent, value) for fluent, value in current.items())
    return dataclasses.replace(problem, init_atoms=atoms, init_numeric=numeric)


class Replanner:
    """Calls ``planner`` from a state; reports every episode with its wall-clock time."""

    def __init__(
        self,
        planner: Planner,
        world: World,
        domain: Domain,
        problem: Problem,
        *,
        timeout_s: float = 5.0,
    ) -> None:
        self.planner = planner
        self.world = world
        self.domain = domain
        self.problem = problem
        self.timeout_s = timeout_s
        self._direct = isinstance(planner, BuiltinPlanner)

    @property
    def name(self) -> str:
        return str(getattr(self.planner, "name", type(self.planner).__name__))

    def plan(self, state: State, cause: str) -> PlanningEpisode:
        """A plan from ``state``; planner exceptions become ``PlanStatus.ERROR``."""
        start = time.perf_counter()
        try:
            if self._direct:
                result = solve_task(self.world.task, state, self.timeout_s)
            else:
                problem = problem_from_state(self.problem, self.world, state)
                result = self.planner.solve(self.domain, problem, self.timeout_s)
        except Exception as error:  # a planner crash must not crash the session
            result = PlanResult(
                PlanStatus.ERROR, None, PlanStats(), self.name, f"{type(error).__name__}: {error}"
            )
        return PlanningEpisode(cause, result, time.perf_counter() - start)
