"""A plan rendered as the dialogue it produces (pure function, shared by every front end)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import TYPE_CHECKING

from hriplan.planner.api import PlanStep

if TYPE_CHECKING:
    from hriplan.model.compiler import CompiledTask
    from hriplan.model.interaction import CommunicativeAct


def _answer_summary(act: CommunicativeAct, lang: str) -> str:
    answer = act.answer
    if answer is None:
        return "any answer"
    if answer.type == "option" and answer.options:
        return "one of: " + ", ".join(option.id for option in answer.options)
    return answer.type.replace("_", " ")


def describe_step(compiled: CompiledTask, step: PlanStep, said: Counter[str], lang: str) -> str:
    """One line (or two) saying what the robot does for ``step``."""
    name, args = step.name, step.args
    if name == "configure-interaction":
        return f"[configure] language {lang}; task {compiled.interaction.name}"
    if name in ("communicate", "communicate-and-execute-behavior"):
        act = compiled.act(args[1])
        said[act.name] += 1
        repetition = said[act.name]
        again = f" (repetition {repetition})" if repetition > 1 else ""
        text = f'robot says{again}: "{act.text(lang, repetition)}"'
        if name == "communicate-and-execute-behavior":
            behavior = compiled.behavior(args[2])
            text += f"  + behaviour {behavior.name}"
        return text
    if name == "receive-response":
        act = compiled.act(args[1])
        return f"  robot waits for the answer ({_answer_summary(act, lang)})"
    if name == "validate-response-plausability":
        return "  robot checks the answer is plausible"
    if name == "validate-response-correctness":
        act = compiled.act(args[1])
        truth = ""
        if act.answer is not None and act.answer.correct is not None:
            fields = act.answer.correct.model_dump(exclude_none=True)
            truth = " (" + ", ".join(f"{k}: {v}" for k, v in fields.items()) + ")"
        return f"  robot checks the answer is correct{truth}"
    if name in ("validate-plausibility-and-hint", "validate-correction-and-hint"):
        hint = compiled.act(args[2])
        said[hint.name] += 1
        shown = f"  + behaviour {compiled.behavior(hint.behavior).name}" if hint.behavior else ""
        what = "plausible" if "plausibility" in name else "correct"
        spoken = hint.text(lang, said[hint.name])
        return f'  answer not {what}: robot gives a hint: "{spoken}"{shown}'
    if name == "offer-confirmation":
        return "robot repeats the answer and asks to confirm it"
    if name == "receive-confirmation":
        return "  robot waits for the confirmation"
    if name == "offer-response-change":
        return "robot asks for the right answer"
    if name == "receive-changed-response":
        return "  robot waits for the changed answer"
    if name == "end-component-interaction":
        return f"-- end of {compiled.component(args[0]).title_text(lang)}"
    if name == "prepare-component-farewell":
        return "  (answer obtained: go on to the component's farewell)"
    if name == "raise-response-failed-event":
        act = compiled.act(args[1])
        return f"  no usable answer after {act.max_repetitions} tries: response failed"
    if name == "handle-wrong-response":
        return f"  {_behavior_text(compiled, args[3], lang)}; go on with the next act"
    if name.startswith("raise-component-failed-event"):
        return f"  component {compiled.component(args[0]).id} failed"
    if name == "skip-component":
        return (
            f"  {_behavior_text(compiled, args[2], lang)}; skip {compiled.component(args[0]).id}"
            " (the supervisor will be called at the end)"
        )
    if name == "switch-to-alternative-component":
        return f"  switch to the alternative {compiled.component(args[1]).id}"
    if name == "raise-max-component-failed-event":
        return f"too many failed components: {_behavior_text(compiled, args[2], lang)}"
    if name in ("handle-event-and-resume", "handle-event-and-go-back"):
        event = compiled.event(args[1])
        action = "resume" if name.endswith("resume") else f"go back to {compiled.act(args[3]).id}"
        return f"event {event.name}: {_behavior_text(compiled, args[2], lang)}; {action}"
    if name == "finish-interaction-ok":
        return "[end] the interaction is finished"
    if name == "finish-interaction-call-supervisor":
        return "[end] the interaction is finished; the supervisor is called"
    return str(step)


def _behavior_text(compiled: CompiledTask, name: str, lang: str) -> str:
    behavior = compiled.behavior(name)
    spoken = behavior.text(lang)
    return f'{behavior.command}: "{spoken}"' if spoken else f"behaviour {behavior.command}"


def explain_plan(compiled: CompiledTask, plan: Sequence[PlanStep], lang: str) -> str:
    """Number each step and say what it means for the dialogue."""
    said: Counter[str] = Counter()
    width = len(str(max(len(plan) - 1, 0)))
    lines = []
    for index, step in enumerate(plan):
        lines.append(f"{index:>{width}}  {describe_step(compiled, step, said, lang)}")
    return "\n".join(lines) + ("\n" if lines else "")
