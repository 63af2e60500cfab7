"""Percepts overwrite external facts only; the sensed state becomes a problem to replan from."""

from __future__ import annotations

import pytest

from hriplan.model import EXTERNAL_PREDICATES, PERCEPT_FACTS, PerceptKind, compile_task
from hriplan.model.judge import Judgement
from hriplan.model.sensing import problem_from_state, sensed_atoms
from hriplan.pddl.model import Atom, FluentRef


@pytest.mark.parametrize("kind", list(PerceptKind))
def test_percepts_touch_external_facts_only(kind: PerceptKind) -> None:
    assert {update.symbol for update in PERCEPT_FACTS[kind]} <= EXTERNAL_PREDICATES


def test_answer_sets_the_judgement() -> None:
    start = {Atom("waiting_for_response"), Atom("responses_seen", ("q",))}
    atoms = sensed_atoms(
        start, PerceptKind.ANSWER, component="q", judgement=Judgement(True, False, "x", 0)
    )
    assert Atom("response_received", ("q",)) in atoms
    assert Atom("response_is_plausible", ("q",)) in atoms
    assert Atom("response_is_correct", ("q",)) not in atoms
    assert Atom("waiting_for_response") not in atoms
    assert Atom("responses_seen", ("q",)) in atoms  # not external: untouched


def test_event_needs_the_event_and_stops_the_interaction() -> None:
    with pytest.raises(ValueError, match="needs the detected event"):
        sensed_atoms({Atom("can_continue")}, PerceptKind.EVENT, component="q")
    atoms = sensed_atoms(
        {Atom("can_continue")}, PerceptKind.EVENT, component="q", event="patient_absent"
    )
    assert atoms == {Atom("detected_event", ("patient_absent",))}


def test_problem_from_state_keeps_objects_and_goal() -> None:
    compiled = compile_task("gds15")
    fluents = {init.fluent: init.value for init in compiled.problem.init_numeric}
    fluents[FluentRef("current_component")] = 3.0
    problem = problem_from_state(compiled.problem, compiled.problem.init_atoms, fluents)
    assert problem.objects == compiled.problem.objects and problem.goal == compiled.problem.goal
    values = {init.fluent: init.value for init in problem.init_numeric}
    assert values[FluentRef("current_component")] == 3.0
