"""Checks of a task file beyond its schema, each naming the YAML path, line and a fix.

Errors make the task impossible or unsafe to run; warnings point at what is probably a
mistake. A task without errors always compiles to a solvable problem: every directive act
can fail over (its response-failed event), every component can be finished or failed and
skipped, and too many failed components end the interaction with the supervisor called.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from hriplan.errors import TaskFileError
from hriplan.model.loading import LineMap, format_yaml_path, load_task_with_lines
from hriplan.model.standard import FLOW_EVENTS, STANDARD_BEHAVIORS, STANDARD_EVENTS
from hriplan.model.taskfile import ActSpec, Band, ComponentSpec, HintSpec, TaskFile, Text

Severity = Literal["error", "warning"]
PathParts = tuple[str | int, ...]
BehaviorCheck = Callable[[str | None, PathParts], None]
TextCheck = Callable[[Text | None, PathParts, str], None]


@dataclass(frozen=True, slots=True)
class TaskIssue:
    """One problem found in a task file."""

    severity: Severity
    yaml_path: str
    message: str
    hint: str
    line: int | None = None
    file: str | None = None

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def __str__(self) -> str:
        where = ":".join(str(p) for p in (self.file, self.line) if p is not None)
        head = f"{where}: " if where else ""
        return f"{head}{self.severity}: {self.message} [at {self.yaml_path}]\n  hint: {self.hint}"

    def to_error(self) -> TaskFileError:
        return TaskFileError(
            self.message, yaml_path=self.yaml_path, file=self.file, line=self.line, hint=self.hint
        )


def raise_first_error(issues: Iterable[TaskIssue], task: TaskFile) -> None:
    """Raise the first error (as TaskFileError) if there is one."""
    for issue in issues:
        if issue.is_error:
            raise issue.to_error()


class _Collector:
    def __init__(self, task: TaskFile, lines: LineMap | None) -> None:
        self.task = task
        self.lines = lines
        self.issues: list[TaskIssue] = []

    def add(self, severity: Severity, path: PathParts, message: str, hint: str) -> None:
        line = self.lines.line_of(path) if self.lines is not None else None
        self.issues.append(
            TaskIssue(severity, format_yaml_path(path), message, hint, line, self.task.source_file)
        )

    def error(self, path: PathParts, message: str, hint: str) -> None:
        self.add("error", path, message, hint)

    def warning(self, path: PathParts, message: str, hint: str) -> None:
        self.add("warning", path, message, hint)


def _lines_of_source(task: TaskFile) -> LineMap | None:
    if task.source_file is None:
        return None
    try:
        loaded, lines = load_task_with_lines(Path(task.source_file))
    except TaskFileError:
        return None
    return lines if loaded == task else None


def _languages_of(text: Text | None) -> set[str] | None:
    """Languages a text names explicitly (None: it applies to every language)."""
    if text is None or isinstance(text, str | list):
        return None
    return set(text)


def check_task(task: TaskFile, lines: LineMap | None = None) -> list[TaskIssue]:
    """Every problem found in ``task`` (errors first, then warnings, in file order).

    Lines come from ``lines``, or, for a task loaded from a file that is unchanged since,
    from that file.
    """
    if lines is None:
        lines = _lines_of_source(task)
    out = _Collector(task, lines)
    behaviors = set(STANDARD_BEHAVIORS) | set(task.behaviors)
    events = set(STANDARD_EVENTS) | set(FLOW_EVENTS) | set(task.events)
    languages = set(task.languages)

    def check_behavior(behavior: str | None, path: PathParts) -> None:
        if behavior is not None and behavior not in behaviors:
            out.error(
                path,
                f"unknown behaviour {behavior!r}",
                f"declare it under `behaviors:` or use one of: {', '.join(sorted(behaviors))}",
            )

    def check_text(text: Text | None, path: PathParts, what: str) -> None:
        named = _languages_of(text)
        if named is None:
            if isinstance(text, list) and not text:
                out.error(path, f"{what} has no phrasing", "write at least one sentence")
            return
        missing = languages - named
        if missing:
            out.error(
                path,
                f"{what} has no text in {', '.join(sorted(missing))}",
                f"add `{sorted(missing)[0]}: ...` or remove the language from `languages`",
            )
        extra = named - languages
        if extra:
            out.warning(
                path,
                f"{what} has texts in undeclared language(s) {', '.join(sorted(extra))}",
                "add them to `languages` or remove them",
            )

    check_text(task.title, ("title",), "the title")
    if len(set(task.languages)) != len(task.languages):
        out.error(("languages",), "a language is listed twice", "list each language once")
    for event_id, event in task.events.items():
        check_behavior(event.behavior, ("events", event_id, "behavior"))
        if event_id in FLOW_EVENTS and event.kind != "interrupt":
            out.error(
                ("events", event_id, "kind"),
                f"{event_id!r} is raised by the interaction itself; its kind cannot change",
                "only set its `behavior`",
            )
    for behavior_id, behavior in task.behaviors.items():
        check_text(behavior.say, ("behaviors", behavior_id, "say"), f"behaviour {behavior_id!r}")

    ids = Counter(c.id for c in task.components)
    nominal_ids = {c.id for c in task.components if c.alternative_for is None}
    alternatives = Counter(c.alternative_for for c in task.components if c.alternative_for)
    if not nominal_ids:
        out.error(("components",), "every component is an alternative", "add a nominal component")
    seen: set[str] = set()
    for index, component in enumerate(task.components):
        path: PathParts = ("components", index)
        if ids[component.id] > 1 and component.id in seen:
            out.error(
                (*path, "id"),
                f"component id {component.id!r} is used twice",
                "give every component its own id",
            )
        seen.add(component.id)
        if component.alternative_for is not None:
            target = component.alternative_for
            if target == component.id:
                out.error(
                    (*path, "alternative_for"),
                    "a component cannot be its own alternative",
                    "name another component",
                )
            elif target not in ids:
                out.error(
                    (*path, "alternative_for"),
                    f"alternative_for {target!r} points to no component",
                    f"use one of: {', '.join(sorted(nominal_ids))}",
                )
            elif target not in nominal_ids:
                out.error(
                    (*path, "alternative_for"),
                    f"{target!r} is itself an alternative; alternatives cannot be chained",
                    "point to the nominal component",
                )
            elif alternatives[target] > 1:
                out.error(
                    (*path, "alternative_for"),
                    f"{target!r} has more than one alternative",
                    "keep one alternative per component",
                )
        check_text(component.title, (*path, "title"), "the component title")
        for event_id, behavior_id in component.events.items():
            if event_id not in events:
                out.error(
                    (*path, "events", event_id),
                    f"unknown event {event_id!r}",
                    f"declare it under `events:` or use one of: {', '.join(sorted(events))}",
                )
            check_behavior(behavior_id, (*path, "events", event_id))
        _check_component(out, component, path, check_behavior, check_text)

    _check_references(out, task)
    _check_scoring(out, task)
    return sorted(out.issues, key=lambda issue: (not issue.is_error,))


def _check_component(
    out: _Collector,
    component: ComponentSpec,
    path: PathParts,
    check_behavior: BehaviorCheck,
    check_text: TextCheck,
) -> None:
    act_ids = Counter(act.id for act in component.acts if act.id)
    directive_positions: list[int] = []
    farewells: list[int] = []
    for index, act in enumerate(component.acts):
        act_path: PathParts = (*path, "acts", index)
        kinds = [k for k in ("say", "ask", "do") if getattr(act, k) is not None]
        if len(kinds) != 1:
            out.error(
                act_path,
                "an act needs exactly one of `say`, `ask` or `do`"
                + (f" (it has {', '.join(kinds)})" if kinds else ""),
                "split it into one act per sentence, or add the missing text",
            )
            continue
        kind = kinds[0]
        check_text(getattr(act, kind), (*act_path, kind), f"act {act.id or index}")
        if act.id and act_ids[act.id] > 1:
            out.error((*act_path, "id"), f"act id {act.id!r} is used twice", "make act ids unique")
        check_behavior(act.behavior, (*act_path, "behavior"))
        check_behavior(act.on_fail, (*act_path, "on_fail"))
        if act.farewell:
            farewells.append(index)
        if kind == "say":
            if act.answer is not None:
                out.error(
                    (*act_path, "answer"),
                    "a `say` act expects no answer",
                    "use `ask:` (spoken answer) or `do:` (something the robot detects)",
                )
            if act.hint is not None:
                out.warning(
                    (*act_path, "hint"),
                    "a hint on a `say` act is never used",
                    "move it to the question",
                )
            continue
        directive_positions.append(index)
        _check_answer(out, act, act_path, check_behavior, check_text)
    directive_count = len(directive_positions)
    required = component.responses_required
    if required is not None and required > directive_count:
        out.error(
            (*path, "responses_required"),
            f"the component needs {required} responses but asks only {directive_count} question(s)",
            f"lower responses_required to at most {directive_count} or add questions",
        )
    if len(farewells) > 1:
        out.error(
            (*path, "acts", farewells[1], "farewell"),
            "only the first act of the farewell is marked `farewell: true`",
            "remove the mark from the later acts",
        )
    if farewells:
        first = farewells[0]
        if first in directive_positions or (
            directive_positions and first < directive_positions[-1]
        ):
            out.error(
                (*path, "acts", first, "farewell"),
                "the farewell must come after every question of the component",
                "move the farewell act after the last `ask`/`do` act",
            )
        if not directive_positions:
            out.warning(
                (*path, "acts", first, "farewell"),
                "a farewell only matters in a component with questions",
                "remove `farewell: true`",
            )
        if (required if required is not None else 1) == 0:
            out.error(
                (*path, "responses_required"),
                "with no response required the farewell would skip every question",
                "require at least one response or remove `farewell: true`",
            )
    if component.confirm and directive_count == 0:
        out.error(
            (*path, "confirm"),
            "nothing to confirm: the component asks no question",
            "remove `confirm: true`",
        )


def _check_answer(
    out: _Collector,
    act: ActSpec,
    path: PathParts,
    check_behavior: BehaviorCheck,
    check_text: TextCheck,
) -> None:
    answer = act.answer
    read = act.read_options if act.read_options is not None else out.task.defaults.read_options
    if isinstance(act.hint, HintSpec):
        check_text(act.hint.say, (*path, "hint", "say"), "the hint")
        check_behavior(act.hint.behavior, (*path, "hint", "behavior"))
    elif act.hint is not None:
        check_text(act.hint, (*path, "hint"), "the hint")
    if act.hint is not None and (act.max_repetitions or out.task.defaults.max_repetitions) < 2:
        out.warning(
            (*path, "hint"),
            "with max_repetitions 1 the hint can never be given",
            "allow at least 2 repetitions",
        )
    if answer is None:
        return
    apath: PathParts = (*path, "answer")
    if answer.type == "option":
        if not answer.options:
            out.error(
                (*apath, "options"),
                "a closed question has no options, so no answer can be plausible",
                "list the options (id, text, points) or use another answer type",
            )
        option_ids = Counter(option.id for option in answer.options)
        for index, option in enumerate(answer.options):
            if option_ids[option.id] > 1:
                out.error(
                    (*apath, "options", index, "id"),
                    f"option id {option.id!r} is used twice",
                    "make option ids unique",
                )
            check_text(option.text, (*apath, "options", index, "text"), f"option {option.id!r}")
    elif answer.options and answer.type != "yes_no":
        out.warning(
            (*apath, "options"),
            f"options are only used by `option` answers, not {answer.type!r}",
            "set `type: option` or remove the options",
        )
    if read and act.read_options and not answer.options:
        out.warning((*path, "read_options"), "there are no options to read", "remove read_options")
    if answer.type == "pose" and answer.pose is None:
        out.error(
            (*apath, "pose"),
            "a pose answer needs the target pose",
            "add `pose:` with left/right joint angles and hold_s",
        )
    if (
        answer.required == "correct"
        and answer.correct is None
        and answer.type
        not in (
            "detection",
            "motor",
            "pose",
        )
    ):
        out.error(
            (*apath, "required"),
            "the act requires a correct answer but says nothing about what is correct",
            "add `correct:` (today, place, value, any_of, words…) or require only `plausible`",
        )
    if answer.min is not None and answer.max is not None and answer.min > answer.max:
        out.error((*apath, "min"), "min is larger than max", "swap them")


def _check_references(out: _Collector, task: TaskFile) -> None:
    """``recall_of``/``previous_act`` and scoring ids must name acts of the task."""
    acts = _acts_by_qualified_id(task)
    known = acts.keys()
    for ci, component in enumerate(task.components):
        for ai, act in enumerate(component.acts):
            correct = act.answer.correct if act.answer else None
            if correct is None:
                continue
            for key in ("recall_of", "previous_act"):
                target = getattr(correct, key)
                if target is not None and _qualify(target, component.id) not in known:
                    out.error(
                        ("components", ci, "acts", ai, "answer", "correct", key),
                        f"{key} {target!r} names no act",
                        "write `component.act` with the act's id (set `id:` on that act)",
                    )
            if correct.recall_of is not None:
                source = acts.get(_qualify(correct.recall_of, component.id))
                if source is not None and (
                    source.answer is None
                    or source.answer.correct is None
                    or source.answer.correct.words is None
                ):
                    out.error(
                        ("components", ci, "acts", ai, "answer", "correct", "recall_of"),
                        f"{correct.recall_of!r} has no target words to recall",
                        "point to the registration act (with `correct: {words: ...}`)",
                    )


def _qualify(act_id: str, component_id: str) -> str:
    return act_id if "." in act_id else f"{component_id}.{act_id}"


def _known_act_ids(task: TaskFile) -> set[str]:
    return {f"{c.id}.{a.id}" for c in task.components for a in c.acts if a.id}


def _acts_by_qualified_id(task: TaskFile) -> dict[str, ActSpec]:
    """Acts with an id, by ``component.act`` (the first one where ids repeat)."""
    acts: dict[str, ActSpec] = {}
    for component in task.components:
        for act in component.acts:
            if act.id:
                acts.setdefault(f"{component.id}.{act.id}", act)
    return acts


def _check_scoring(out: _Collector, task: TaskFile) -> None:
    scoring = task.scoring
    known = _known_act_ids(task)
    if scoring.method == "timed":
        if scoring.timing is None:
            out.error(
                ("scoring", "timing"),
                "a timed score needs the start and stop acts",
                "add `timing: {start: component.act, stop: component.act}`",
            )
        else:
            for key in ("start", "stop"):
                target = getattr(scoring.timing, key)
                if target not in known:
                    out.error(
                        ("scoring", "timing", key),
                        f"{key} act {target!r} names no act",
                        "write `component.act` with ids set on those acts",
                    )
    for field_name in ("bands", "rating_bands"):
        bands: Sequence[Band] = getattr(scoring, field_name)
        previous_max: float | None = None
        for index, band in enumerate(bands):
            low, high = band.min, band.max
            if low > high:
                out.error(
                    ("scoring", field_name, index),
                    f"band {index} has min {low} above max {high}",
                    "swap min and max",
                )
            if previous_max is not None and low <= previous_max:
                out.warning(
                    ("scoring", field_name, index),
                    f"band {index} overlaps the band before it",
                    "list bands in increasing order without overlap",
                )
            previous_max = high
    for index, norm in enumerate(scoring.education):
        if norm.max_years is not None and norm.max_years < norm.min_years:
            out.error(
                ("scoring", "education", index),
                "max_years is below min_years",
                "swap them",
            )


def issues_text(issues: Iterable[TaskIssue]) -> str:
    return "\n".join(str(issue) for issue in issues)
