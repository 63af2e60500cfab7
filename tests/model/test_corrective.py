"""Every corrective action of the domain, in a state that calls for it (issue 3, item 8).

Each test plays the nominal plan up to a point, overwrites the external facts as the monitor
would from a percept, replans with the built-in planner, validates the plan, and checks that
the recovery is the one the paper describes.
"""

from __future__ import annotations

from hriplan.model import CompiledTask, PerceptKind, compile_task
from hriplan.model.judge import Judgement
from hriplan.planner.api import PlanStep

from .conftest import names, replan_after, solve

WRONG = Judgement(plausible=True, correct=False, value="x", points=0)
IMPLAUSIBLE = Judgement(plausible=False, correct=False, value="x", points=0)


def receive(act: str):
    return lambda step: step.name == "receive-response" and step.args[1] == act


def test_unanswered_question_is_repeated_then_fails_and_is_skipped(barthel: CompiledTask) -> None:
    problem, plan = barthel.problem, solve(barthel)
    for repetition in (2, 3):
        problem, plan = replan_after(
            barthel, problem, plan, receive("feeding_a1"), PerceptKind.NO_ANSWER
        )
        assert plan[0] == PlanStep("communicate", ("feeding", "feeding_a1")), repetition
    problem, plan = replan_after(
        barthel, problem, plan, receive("feeding_a1"), PerceptKind.NO_ANSWER
    )
    head = names(plan[:5])
    assert head == [
        "raise-response-failed-event",
        "handle-wrong-response",
        "raise-component-failed-event-max-repetitions",
        "skip-component",
        "communicate",
    ] or head[:2] == ["raise-response-failed-event", "handle-wrong-response"]
    assert "skip-component" in names(plan)
    skip = next(step for step in plan if step.name == "skip-component")
    assert skip.args[0] == "feeding"
    assert plan[-1].name == "finish-interaction-call-supervisor"


def test_event_in_a_question_goes_back_to_the_restoration_point(barthel: CompiledTask) -> None:
    plan = solve(barthel)
    _, replanned = replan_after(
        barthel,
        barthel.problem,
        plan,
        receive("bathing_a1"),
        PerceptKind.EVENT,
        event="patient_absent",
    )
    first = replanned[0]
    assert first.name == "handle-event-and-go-back"
    assert first.args[:3] == ("bathing", "patient_absent", "call_patient")
    assert replanned[1] == PlanStep("communicate", ("bathing", first.args[3]))
    assert replanned[-1].name == "finish-interaction-ok"


def test_event_without_restoration_points_resumes(barthel: CompiledTask) -> None:
    plan = solve(barthel)
    is_intro = lambda step: step.name == "communicate" and step.args[1] == "intro_s1"  # noqa: E731
    _, replanned = replan_after(
        barthel, barthel.problem, plan, is_intro, PerceptKind.EVENT, event="doctor_needed"
    )
    assert replanned[0] == PlanStep(
        "handle-event-and-resume", ("intro", "doctor_needed", "call_doctor")
    )
    assert replanned[1] == PlanStep("communicate", ("intro", "intro_s2"))


def test_implausible_answer_gets_the_hint_then_the_question_again() -> None:
    gds = compile_task("gds15")
    plan = solve(gds)
    _, replanned = replan_after(
        gds, gds.problem, plan, receive("bored_a1"), PerceptKind.ANSWER, judgement=IMPLAUSIBLE
    )
    assert replanned[0] == PlanStep(
        "validate-plausibility-and-hint", ("bored", "bored_a1", "bored_a1_hint")
    )
    assert replanned[1] == PlanStep("communicate", ("bored", "bored_a1"))


def test_implausible_answer_without_hint_is_asked_again(barthel: CompiledTask) -> None:
    plan = solve(barthel)
    _, replanned = replan_after(
        barthel,
        barthel.problem,
        plan,
        receive("toilet_a1"),
        PerceptKind.ANSWER,
        judgement=IMPLAUSIBLE,
    )
    assert names(replanned[:3]) == [
        "validate-response-plausability",
        "communicate",
        "receive-response",
    ]
    assert replanned[1].args[1] == "toilet_a1"


def test_wrong_registration_gets_the_correction_hint() -> None:
    mmse = compile_task("mmse")
    plan = solve(mmse)
    _, replanned = replan_after(
        mmse,
        mmse.problem,
        plan,
        receive("registration_words"),
        PerceptKind.ANSWER,
        judgement=WRONG,
    )
    assert replanned[0].name == "validate-correction-and-hint"
    assert replanned[0].args[2] == "registration_words_hint"
    assert replanned[1] == PlanStep("communicate", ("registration", "registration_words"))


def test_unconfirmed_answer_is_changed(corrective: CompiledTask) -> None:
    plan = solve(corrective)
    assert "offer-confirmation" in names(plan) and "receive-confirmation" in names(plan)
    is_confirm = lambda step: step.name == "receive-confirmation"  # noqa: E731
    _, replanned = replan_after(
        corrective, corrective.problem, plan, is_confirm, PerceptKind.NOT_CONFIRMED
    )
    assert names(replanned[:2]) == ["offer-response-change", "receive-changed-response"]
    assert replanned[-1].name == "finish-interaction-ok"


def test_answer_at_the_first_way_jumps_to_the_farewell(corrective: CompiledTask) -> None:
    plan = solve(corrective)
    steps = names(plan)
    index = steps.index("prepare-component-farewell")
    assert plan[index].args == ("pain", "pain_t1")
    assert "pain_a2" not in {arg for step in plan for arg in step.args}


def test_failed_component_switches_to_its_alternative(corrective: CompiledTask) -> None:
    problem, plan = corrective.problem, solve(corrective)
    for _ in range(3):
        problem, plan = replan_after(
            corrective, problem, plan, receive("mood_a1"), PerceptKind.NO_ANSWER
        )
    steps = names(plan)
    assert "switch-to-alternative-component" in steps
    switch = plan[steps.index("switch-to-alternative-component")]
    assert switch.args[:2] == ("mood", "mood_tablet")
    after = plan[steps.index("switch-to-alternative-component") + 1]
    assert after == PlanStep("communicate", ("mood_tablet", "mood_tablet_a1"))
    # the alternative ends like its original and the interaction goes on with the next one
    assert PlanStep("end-component-interaction", ("mood_tablet", "mood_tablet_a1")) in plan
    assert PlanStep("communicate", ("bye", "bye_s1")) in plan
    assert plan[-1].name == "finish-interaction-ok"


def test_component_fails_when_every_way_of_asking_fails(corrective: CompiledTask) -> None:
    problem, plan = corrective.problem, solve(corrective)
    for act in ("pain_a1",) * 3 + ("pain_a2",) * 3:
        problem, plan = replan_after(corrective, problem, plan, receive(act), PerceptKind.NO_ANSWER)
    steps = names(plan)
    assert "raise-component-failed-event-no-response" in steps or (
        "raise-component-failed-event-max-repetitions" in steps
    )
    assert "skip-component" in steps
    assert plan[-1].name == "finish-interaction-call-supervisor"


def test_too_many_failed_components_end_the_interaction(corrective: CompiledTask) -> None:
    problem, plan = corrective.problem, solve(corrective)
    # max_failed_components is 2: the second failed component ends the interaction, even
    # though it has an alternative.
    for act in ("pain_a1",) * 3 + ("pain_a2",) * 3 + ("mood_a1",) * 3:
        problem, plan = replan_after(corrective, problem, plan, receive(act), PerceptKind.NO_ANSWER)
    steps = names(plan)
    assert "raise-max-component-failed-event" in steps
    assert "switch-to-alternative-component" not in steps
    assert steps[-1] == "finish-interaction-call-supervisor"
    assert "communicate" not in steps[steps.index("raise-max-component-failed-event") :]


def test_the_recipient_can_ask_to_skip_a_question(barthel: CompiledTask) -> None:
    plan = solve(barthel)
    _, replanned = replan_after(
        barthel,
        barthel.problem,
        plan,
        receive("stairs_a1"),
        PerceptKind.EVENT,
        event="skip_requested",
    )
    assert replanned[0] == PlanStep("skip-component", ("stairs", "skip_requested", "ignore"))
    assert replanned[-1].name == "finish-interaction-call-supervisor"


NO_RESPONSE_TASK = """\
title: no response
components:
  - id: q
    max_failed_responses: 2
    acts:
      - ask: Anything to add?
        answer: {type: text}
      - say: Thank you.
  - id: bye
    acts:
      - say: Goodbye.
"""


def test_component_fails_when_its_acts_run_out_without_a_response() -> None:
    from hriplan.model import parse_task_text

    task, _ = parse_task_text(NO_RESPONSE_TASK)
    compiled = compile_task(task)
    problem, plan = compiled.problem, solve(compiled)
    for _ in range(3):
        problem, plan = replan_after(
            compiled, problem, plan, receive("q_a1"), PerceptKind.NO_ANSWER
        )
    assert names(plan[:4]) == [
        "raise-response-failed-event",
        "handle-wrong-response",
        "communicate",
        "raise-component-failed-event-no-response",
    ]
    assert plan[2] == PlanStep("communicate", ("q", "q_t1"))
    assert names(plan[4:6]) == ["skip-component", "communicate"]
    assert plan[-1].name == "finish-interaction-call-supervisor"
