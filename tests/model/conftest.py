"""Shared helpers for the model tests: plan, validate, and replay a sensed state."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

import pytest

from hriplan.model import CompiledTask, PerceptKind, compile_task
from hriplan.model.judge import Judgement
from hriplan.model.sensing import problem_from_state, sensed_atoms
from hriplan.pddl.model import Problem
from hriplan.planner.api import Plan, PlanStep
from hriplan.planner.builtin import BuiltinPlanner
from hriplan.planner.validate import simulate, validate_plan

DATA = Path(__file__).parent / "data"


def solve(compiled: CompiledTask, problem: Problem | None = None) -> Plan:
    """Plan with the built-in planner and check the plan with the validator."""
    problem = problem or compiled.problem
    result = BuiltinPlanner().solve(compiled.domain, problem, 60)
    assert result.solved, result.message
    assert result.plan is not None
    report = validate_plan(compiled.domain, problem, result.plan)
    assert report.valid, str(report)
    return result.plan


def names(plan: Iterable[PlanStep]) -> list[str]:
    return [step.name for step in plan]


def replan_after(
    compiled: CompiledTask,
    problem: Problem,
    plan: Plan,
    is_step: Callable[[PlanStep], bool],
    percept: PerceptKind,
    *,
    event: str | None = None,
    judgement: Judgement | None = None,
) -> tuple[Problem, Plan]:
    """Execute ``plan`` (from ``problem``) up to and including the first step matching
    ``is_step``, overwrite the external facts with ``percept`` (as the monitor does) and
    replan from there. Returns the new problem and its plan."""
    index = next(i for i, step in enumerate(plan) if is_step(step))
    simulation = simulate(compiled.domain, problem, plan[: index + 1])
    state = simulation.states[-1]
    component = compiled.component(plan[index].args[0]).name if plan[index].args else ""
    atoms = sensed_atoms(
        state.atoms, percept, component=component, event=event, judgement=judgement
    )
    sensed = problem_from_state(problem, atoms, state.fluents)
    return sensed, solve(compiled, sensed)


@pytest.fixture(scope="session")
def barthel() -> CompiledTask:
    return compile_task("barthel")


@pytest.fixture(scope="session")
def corrective() -> CompiledTask:
    return compile_task(DATA / "corrective.yaml")
