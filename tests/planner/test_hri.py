"""The built-in planner on the general HRI domain (compiled Barthel task) and replanning."""

from __future__ import annotations

import pytest

from hriplan.planner.api import PlanStatus
from hriplan.planner.builtin import BuiltinPlanner, solve_task
from hriplan.planner.grounding import ground
from hriplan.planner.validate import validate_plan

model = pytest.importorskip("hriplan.model")
world = pytest.importorskip("hriplan.execution.world")


@pytest.fixture(scope="module")
def barthel():  # type: ignore[no-untyped-def]
    return model.compile_task("barthel")


def test_barthel_nominal_plan_is_valid(barthel) -> None:  # type: ignore[no-untyped-def]
    result = BuiltinPlanner().solve(barthel.domain, barthel.problem, timeout=30)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan is not None and len(result.plan) > 50
    report = validate_plan(barthel.domain, barthel.problem, result.plan)
    assert report.valid, str(report)


def test_barthel_replans_from_a_sensed_state_without_regrounding(barthel) -> None:  # type: ignore[no-untyped-def]
    external = barthel.external_predicates
    task = ground(
        barthel.domain,
        barthel.problem,
        may_become_true=world.external_atoms(barthel.domain, barthel.problem, external),
        fluent_predicates=external,
    )
    nominal = solve_task(task)
    assert nominal.status is PlanStatus.SOLVED and nominal.plan
    by_step = {action.step: action for action in task.actions}
    state = task.init
    index = next(i for i, step in enumerate(nominal.plan) if step.name == "receive-response")
    for step in nominal.plan[:index]:
        state = by_step[step].apply(state)
    # the patient did not answer: the robot no longer waits and has no response
    sensed_atoms = [a for a in task.true_atoms(state) if a.predicate != "waiting_for_response"]
    values = dict(zip(task.variables, state.values, strict=True))
    sensed = task.state_from(sensed_atoms, values)
    assert sensed != state
    again = solve_task(task, sensed, timeout=10)
    assert again.status is PlanStatus.SOLVED, again.message
    assert again.plan is not None
    current = sensed
    for step in again.plan:
        action = by_step[step]
        assert action.applicable(current), step
        current = action.apply(current)
    assert task.is_goal(current)
