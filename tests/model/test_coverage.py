"""All 25 actions of the domain occur in the plans of the model tests' scenarios."""

from __future__ import annotations

from hriplan.model import CompiledTask, PerceptKind, compile_task, load_general_domain
from hriplan.model.judge import Judgement

from .conftest import replan_after, solve

IMPLAUSIBLE = Judgement(False, False, "x", 0)
WRONG = Judgement(True, False, "x", 0)


def _receive(act: str):
    return lambda step: step.name == "receive-response" and step.args[1] == act


def _no_answers(compiled: CompiledTask, acts: list[str]) -> set[str]:
    problem, plan = compiled.problem, solve(compiled)
    seen = {step.name for step in plan}
    for act in acts:
        problem, plan = replan_after(compiled, problem, plan, _receive(act), PerceptKind.NO_ANSWER)
        seen |= {step.name for step in plan}
    return seen


def test_every_action_is_used_by_some_scenario(corrective: CompiledTask) -> None:
    seen: set[str] = set()
    for name in ("barthel", "rehab", "mmse"):
        seen |= {step.name for step in solve(compile_task(name))}
    seen |= _no_answers(corrective, ["mood_a1"] * 3)  # switch to the alternative
    seen |= _no_answers(corrective, ["pain_a1"] * 3 + ["pain_a2"] * 3 + ["mood_a1"] * 3)
    plan = solve(corrective)
    for step_name, percept, event, judgement in (
        ("receive-confirmation", PerceptKind.NOT_CONFIRMED, None, None),
    ):
        _, replanned = replan_after(
            corrective,
            corrective.problem,
            plan,
            lambda s, n=step_name: s.name == n,
            percept,
            event=event,
            judgement=judgement,
        )
        seen |= {step.name for step in replanned}
    barthel = compile_task("barthel")
    bplan = solve(barthel)
    for act, event in (("feeding_a1", "patient_absent"), ("stairs_a1", "skip_requested")):
        _, replanned = replan_after(
            barthel, barthel.problem, bplan, _receive(act), PerceptKind.EVENT, event=event
        )
        seen |= {step.name for step in replanned}
    _, replanned = replan_after(
        barthel,
        barthel.problem,
        bplan,
        lambda s: s.name == "communicate",
        PerceptKind.EVENT,
        event="low_battery",
    )
    seen |= {step.name for step in replanned}
    gds = compile_task("gds15")
    _, replanned = replan_after(
        gds,
        gds.problem,
        solve(gds),
        _receive("bored_a1"),
        PerceptKind.ANSWER,
        judgement=IMPLAUSIBLE,
    )
    seen |= {step.name for step in replanned}
    mmse = compile_task("mmse")
    _, replanned = replan_after(
        mmse,
        mmse.problem,
        solve(mmse),
        _receive("registration_words"),
        PerceptKind.ANSWER,
        judgement=WRONG,
    )
    seen |= {step.name for step in replanned}
    no_response = compile_task(
        _task(
            "title: t\ncomponents:\n  - id: q\n    max_failed_responses: 2\n    acts:\n"
            "      - ask: x?\n        answer: {type: text}\n      - say: ok\n"
        )
    )
    seen |= _no_answers(no_response, ["q_a1"] * 3)
    assert {action.name for action in load_general_domain().actions} - seen == set()


def _task(text: str):
    from hriplan.model import parse_task_text

    return parse_task_text(text)[0]
