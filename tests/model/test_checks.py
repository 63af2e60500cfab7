"""Task-file errors name the YAML path and line and say how to fix it; passing the checks
means a solvable problem."""

from __future__ import annotations

import textwrap

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hriplan.errors import TaskFileError
from hriplan.model import check_task, compile_task, parse_task_text
from hriplan.planner.builtin import BuiltinPlanner
from hriplan.planner.validate import validate_plan


def issues_of(text: str) -> list[tuple[str, str, int | None, str]]:
    task, lines = parse_task_text(textwrap.dedent(text), file="t.yaml")
    return [(i.severity, i.yaml_path, i.line, i.message) for i in check_task(task, lines=lines)]


def test_yaml_syntax_error_has_a_line() -> None:
    with pytest.raises(TaskFileError) as error:
        parse_task_text("title: x\ncomponents:\n  - id: a\n   acts: [\n", file="t.yaml")
    assert error.value.line is not None and "t.yaml:" in str(error.value)


def test_unknown_field_names_path_and_line() -> None:
    text = "title: x\ncomponents:\n  - id: a\n    acts:\n      - say: hi\n        behaviour: wave\n"
    with pytest.raises(TaskFileError) as error:
        parse_task_text(text, file="t.yaml")
    assert error.value.yaml_path == "components[0].acts[0].behaviour"
    assert error.value.line == 6
    assert "unknown field 'behaviour'" in str(error.value)
    assert error.value.hint


def test_wrong_value_type_names_the_field() -> None:
    text = (
        "title: x\nmax_failed_components: many\n"
        "components:\n  - id: a\n    acts:\n      - say: hi\n"
    )
    with pytest.raises(TaskFileError) as error:
        parse_task_text(text)
    assert error.value.yaml_path == "max_failed_components" and error.value.line == 2


BROKEN = """\
title: Broken
languages: [en, es]
components:
  - id: q1
    acts:
      - ask: {en: How are you?, es: ¿Cómo está?}
        behavior: dance
        answer: {type: option}
  - id: q1
    responses_required: 2
    acts:
      - say: {en: hi}
        farewell: true
  - id: alt
    alternative_for: nowhere
    events: {meteor: ignore, patient_absent: sing}
    acts:
      - say: both
        ask: both
      - ask: What year?
        answer: {type: year, required: correct}
"""


def test_every_problem_is_reported_with_its_line() -> None:
    found = {(path, line): message for _, path, line, message in issues_of(BROKEN)}
    assert found[("components[0].acts[0].behavior", 7)].startswith("unknown behaviour 'dance'")
    assert "no options" in found[("components[0].acts[0].answer.options", 8)]
    assert "used twice" in found[("components[1].id", 9)]
    assert "needs 2 responses" in found[("components[1].responses_required", 10)]
    assert "no text in es" in found[("components[1].acts[0].say", 12)]
    assert "points to no component" in found[("components[2].alternative_for", 15)]
    assert "unknown event 'meteor'" in found[("components[2].events.meteor", 16)]
    assert "unknown behaviour 'sing'" in found[("components[2].events.patient_absent", 16)]
    assert "exactly one of" in found[("components[2].acts[0]", 18)]
    assert (
        "says nothing about what is correct" in found[("components[2].acts[1].answer.required", 21)]
    )


def test_compile_refuses_a_task_with_errors() -> None:
    task, _ = parse_task_text(BROKEN, file="broken.yaml")
    with pytest.raises(TaskFileError):
        compile_task(task)


def test_warnings_do_not_block() -> None:
    text = """\
    title: ok
    components:
      - id: a
        acts:
          - say: hi
            hint: never used
    """
    issues = issues_of(text)
    assert [severity for severity, *_ in issues] == ["warning"]


def test_the_short_example_from_the_docs_runs() -> None:
    text = """\
    title: Sleep
    components:
      - id: sleep
        acts:
          - ask: Do you sleep well?
            answer: {type: yes_no, points: {no: 1}}
    """
    task, lines = parse_task_text(textwrap.dedent(text))
    assert check_task(task, lines=lines) == []
    compiled = compile_task(task)
    result = BuiltinPlanner().solve(compiled.domain, compiled.problem, 30)
    assert result.solved


# ------------------------------------------------------------------ random tasks

acts = st.lists(
    st.sampled_from(["say", "ask", "ask_hint", "do_correct", "say_behavior"]),
    min_size=1,
    max_size=4,
)
components = st.lists(
    st.tuples(acts, st.booleans(), st.booleans(), st.booleans(), st.integers(0, 2)),
    min_size=1,
    max_size=4,
)


def _render(spec: list[tuple[list[str], bool, bool, bool, int]], max_failed: int) -> str:
    lines = ["title: random", f"max_failed_components: {max_failed}", "components:"]
    for index, (kinds, confirm, alternative, farewell, required) in enumerate(spec):
        lines += [f"  - id: c{index}", "    acts:"]
        directive = 0
        for kind in kinds:
            if kind == "say":
                lines.append("      - say: hello")
            elif kind == "say_behavior":
                lines += ["      - say: look", "        behavior: call_patient"]
            elif kind == "ask":
                lines += ["      - ask: yes or no?", "        answer: {type: yes_no}"]
                directive += 1
            elif kind == "ask_hint":
                lines += [
                    "      - ask: a year?",
                    "        answer: {type: year}",
                    "        hint: a year",
                ]
                directive += 1
            else:
                lines += [
                    "      - do: stand up",
                    "        answer: {type: detection, required: correct}",
                ]
                directive += 1
        if farewell and directive and required:
            lines += ["      - say: thanks", "        farewell: true"]
        if confirm and directive:
            lines.append("    confirm: true")
        lines.append(f"    responses_required: {min(required, directive)}")
        if alternative:
            lines += [
                f"  - id: c{index}_alt",
                f"    alternative_for: c{index}",
                "    acts:",
                "      - ask: again?",
                "        answer: {type: yes_no}",
            ]
    return "\n".join(lines) + "\n"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(components, st.integers(1, 3))
def test_a_task_that_passes_the_checks_is_solvable(spec, max_failed) -> None:
    task, lines = parse_task_text(_render(spec, max_failed))
    if any(issue.is_error for issue in check_task(task, lines=lines)):
        return
    compiled = compile_task(task)
    result = BuiltinPlanner().solve(compiled.domain, compiled.problem, 30)
    assert result.solved, result.message
    assert result.plan is not None
    assert validate_plan(compiled.domain, compiled.problem, result.plan).valid


def test_check_task_finds_lines_of_a_loaded_file(tmp_path) -> None:
    from hriplan.model import load_task

    path = tmp_path / "t.yaml"
    path.write_text(
        "title: x\ncomponents:\n  - id: a\n    acts:\n      - ask: hi?\n        on_fail: boom\n",
        encoding="utf-8",
    )
    [issue] = check_task(load_task(path))
    assert (issue.line, issue.file, issue.yaml_path) == (
        6,
        str(path),
        "components[0].acts[0].on_fail",
    )
