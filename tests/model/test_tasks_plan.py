"""Every shipped task compiles, checks clean, and its nominal plan is valid and complete."""

from __future__ import annotations

import pytest

from hriplan.model import check_task, compile_task, list_tasks, load_task
from hriplan.planner.api import PlanStep

from .conftest import names, solve

TASKS = list_tasks()


@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("lang", ["en", "es"])
def test_shipped_task_checks_clean(name: str, lang: str) -> None:
    task = load_task(name)
    assert [issue for issue in check_task(task) if issue.is_error] == []
    compiled = compile_task(name, lang=lang)
    for act in compiled.interaction.all_acts():
        assert act.text(lang), f"{act.name} has no {lang} text"


@pytest.mark.parametrize("name", TASKS)
def test_nominal_plan_visits_every_component_and_act_in_order(name: str) -> None:
    compiled = compile_task(name)
    plan = solve(compiled)
    assert plan[0] == PlanStep("configure-interaction")
    assert plan[-1].name == "finish-interaction-ok"
    said = [step.args[1] for step in plan if step.name.startswith("communicate")]
    expected = [
        act.name for component in compiled.interaction.nominal_components for act in component.acts
    ]
    assert said == expected
    ended = [step.args[0] for step in plan if step.name == "end-component-interaction"]
    assert ended == [c.name for c in compiled.interaction.nominal_components]
    for step in plan:
        if step.name == "receive-response":
            assert compiled.act(step.args[1]).requires_response


def test_barthel_nominal_plan_is_comparable_to_the_papers() -> None:
    compiled = compile_task("barthel")
    plan = solve(compiled)
    # The paper: steps 0-104 (105 actions) without a farewell component; ours adds one
    # farewell component (communicate + end-component-interaction).
    assert len(plan) == 107
    assert names(plan[:14]) == [
        "configure-interaction",
        "communicate",
        "communicate",
        "end-component-interaction",
        "communicate",
        "communicate",
        "communicate",
        "communicate",
        "communicate",
        "communicate",
        "receive-response",
        "validate-response-plausability",
        "communicate",
        "end-component-interaction",
    ]


def test_gds15_is_a_task_file_only() -> None:
    """The paper's claim: a new instrument is a new problem, never a new domain."""
    compiled = compile_task("gds15")
    assert len(compiled.interaction.nominal_components) == 17
    plan = solve(compiled)
    assert sum(1 for step in plan if step.name == "receive-response") == 15


def test_explain_renders_the_dialogue() -> None:
    compiled = compile_task("barthel", lang="es")
    text = compiled.explain(solve(compiled))
    assert "¿Qué respuesta describe cómo come usted?" in text
    assert "Necesito ayuda para cortar o untar" in text
    assert text.splitlines()[0].startswith("  0  [configure]")
    assert "the interaction is finished" in text.splitlines()[-1]


def test_trace_back_from_objects() -> None:
    compiled = compile_task("barthel")
    act = compiled.act("feeding_a1")
    assert act.qualified_id == "feeding.a1" and act.requires_response
    assert compiled.component("feeding_a1").id == "feeding"
    assert compiled.act_by_id("feeding.a1") is act
    assert act.text("en", 2).startswith("Let me ask again")
    assert act.answer is not None and [o.points for o in act.answer.options] == [0, 5, 10]
    assert compiled.component("feeding").event_behaviors["patient_absent"] == "call_patient"
    assert "response_received" in compiled.external_predicates
    assert "repetitions" not in compiled.external_functions


def test_problem_text_round_trips() -> None:
    from hriplan.pddl.parser import parse_problem

    compiled = compile_task("mmse")
    assert parse_problem(compiled.problem_text(), compiled.domain) == compiled.problem
