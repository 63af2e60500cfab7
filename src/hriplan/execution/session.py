"""Sessions end to end: compile a task, ground it once, run it against a robot.

``prepare(task, lang, planner)`` does everything that does not depend on the
patient (compile, ground with the external atoms marked as possibly true,
build the converter's script) once; ``run_simulated`` / ``run_realtime`` then
run one session each, writing a journal and returning a ``SessionOutcome``.
"""

from __future__ import annotations

import dataclasses
import time
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hriplan.execution.converter import (
    ActScript,
    BehaviorScript,
    InteractionScript,
    Judge,
    Judgement,
    ScriptConverter,
    default_judge,
)
from hriplan.execution.drivers import DriveResult, run_realtime, run_virtual
from hriplan.execution.executor import AnswerRecord, Finish, Limits, SessionCore, SessionStats
from hriplan.execution.journal import JOURNAL_VERSION, JournalSink, NullJournal
from hriplan.execution.replanning import Replanner
from hriplan.execution.world import World, external_atoms
from hriplan.model.compiler import CompiledTask, compile_task, normalize_texts
from hriplan.planner.api import Plan, Planner
from hriplan.planner.backends import get_planner
from hriplan.planner.grounding import ground
from hriplan.robots.base import Expect, Option, Percept, RobotBackend, SessionInfo
from hriplan.robots.sim import AnswerSpace, ErrorModel, SimulatedRobot

#: Listen timeout (s) for an act whose task file gives none.
DEFAULT_LISTEN_TIMEOUT_S = 15.0


# ------------------------------------------------------------ preparation


def _expect_of(answer_type: str) -> Expect:
    if answer_type == "detection":
        return Expect.STAGE
    if answer_type == "pose":
        return Expect.POSE
    return Expect.ANSWER


def script_from_compiled(
    compiled: CompiledTask, lang: str, judge: Judge | None = None
) -> InteractionScript:
    """The converter's script (texts, options, behaviours, events) of a compiled task."""
    interaction = compiled.interaction
    languages = interaction.languages
    acts: dict[str, ActScript] = {}
    for act in interaction.all_acts():
        answer = act.answer
        options: tuple[Option, ...] = ()
        answer_type = "text"
        timeout = DEFAULT_LISTEN_TIMEOUT_S
        if answer is not None:
            answer_type = answer.type
            options = tuple(
                Option(spec.id, _first(normalize_texts(spec.text, languages), lang))
                for spec in answer.options
            )
            if answer.max_seconds:
                timeout = float(answer.max_seconds)
        acts[act.name] = ActScript(
            act=act.name,
            component=act.component,
            texts=dict(act.texts),
            options=options,
            answer_type=answer_type,
            expect=_expect_of(answer_type),
            target=act.id,
            listen_timeout_s=timeout,
            behavior=act.behavior,
            hint_behavior=act.behavior if act.kind == "hint" else None,
        )
    behaviors = {
        behavior.name: BehaviorScript(
            name=behavior.name,
            command=behavior.command or behavior.name,
            args=tuple(sorted((str(k), str(v)) for k, v in behavior.args.items())),
            texts=dict(behavior.texts),
        )
        for behavior in interaction.behaviors
    }
    silent = frozenset(
        name for name, behavior in behaviors.items() if behavior.command in {"none", "ignore"}
    )
    event_names = {event.name for event in interaction.events}
    wanted = {
        "person_lost": "patient_absent",
        "doctor_requested": "doctor_needed",
        "battery_low": "low_battery",
        "stop": "stop_pressed",
    }
    event_of_percept = {kind: name for kind, name in wanted.items() if name in event_names}
    component_at = {c.position: c.name for c in interaction.components if c.alternative_for is None}
    return InteractionScript(
        task=interaction.name,
        lang=lang,
        acts=acts,
        behaviors=behaviors,
        event_of_percept=event_of_percept,
        judge=judge or default_judge,
        component_at=component_at,
        silent_behaviors=silent | {"ignore", "none"},
    )


def _first(texts: Mapping[str, tuple[str, ...]], lang: str) -> str:
    phrasings = texts.get(lang) or texts.get("en") or next(iter(texts.values()), ())
    return phrasings[0] if phrasings else ""


@dataclass(slots=True)
class PreparedTask:
    """A task compiled and grounded once, shared by every session of it."""

    name: str
    lang: str
    compiled: CompiledTask
    world: World
    script: InteractionScript
    answer_spaces: Mapping[str, AnswerSpace]
    prepare_seconds: float
    nominal_plan: Plan = ()
    nominal_planning_s: float = 0.0

    @property
    def nominal_length(self) -> int:
        return len(self.nominal_plan)


def prepare(task: str, lang: str = "en", planner: Planner | None = None) -> PreparedTask:
    """Compile ``task`` (shipped name or path), ground it, plan its nominal flow."""
    started = time.perf_counter()
    compiled = compile_task(task, lang)
    domain, problem = compiled.domain, compiled.problem
    may_become_true = external_atoms(domain, problem, compiled.external_predicates)
    grounded = ground(
        domain,
        problem,
        may_become_true=may_become_true,
        fluent_predicates=compiled.external_predicates,
    )
    world = World(
        grounded,
        external_predicates=compiled.external_predicates,
        external_functions=compiled.external_functions,
    )
    script = script_from_compiled(compiled, lang, _model_judge(compiled))
    prepared = PreparedTask(
        name=str(task),
        lang=lang,
        compiled=compiled,
        world=world,
        script=script,
        answer_spaces=_answer_spaces(compiled, lang),
        prepare_seconds=time.perf_counter() - started,
    )
    replanner = Replanner(planner or get_planner("builtin"), world, domain, problem)
    episode = replanner.plan(world.initial_state, "nominal plan")
    if episode.result.solved and episode.result.plan is not None:
        prepared.nominal_plan = episode.result.plan
        prepared.nominal_planning_s = episode.seconds
    return prepared


def _model_judge(compiled: CompiledTask) -> Judge | None:
    """The model's answer judge when the model provides one (``hriplan.model.judging``)."""
    try:
        from hriplan.model import judging  # type: ignore[attr-defined]
    except ImportError:
        return None
    judge_answer = getattr(judging, "judge_answer", None)
    if judge_answer is None:
        return None
    return _wrap_model_judge(compiled, judge_answer)


def _wrap_model_judge(compiled: CompiledTask, judge_answer: Any) -> Judge:
    def judge(act: ActScript, percept: Percept, history: Sequence[AnswerRecord]) -> Judgement:
        base = default_judge(act, percept, history)
        if act.expect is not Expect.ANSWER:
            return base
        raw = getattr(percept, "value", None)
        if raw is None:
            return base
        context = {"answers": {r.act: r.value for r in history if r.value is not None}}
        verdict = judge_answer(compiled.act(act.act), raw, context)
        value = getattr(verdict, "value", raw)
        return Judgement(
            None if value is None else str(value),
            bool(getattr(verdict, "plausible", base.plausible)),
            bool(getattr(verdict, "correct", base.correct)),
        )

    return judge


def _answer_spaces(compiled: CompiledTask, lang: str) -> dict[str, AnswerSpace]:
    """What the simulated patient may say to open questions (from the model, if it says)."""
    provider = getattr(compiled, "answer_space", None)
    spaces: dict[str, AnswerSpace] = {}
    if provider is None:
        return spaces
    for act in compiled.interaction.all_acts():
        if act.answer is None or act.answer.options:
            continue
        space = provider(act, lang)
        if space is not None:
            spaces[act.name] = AnswerSpace(
                correct=tuple(space.get("correct", ())),
                plausible=tuple(space.get("plausible", ())),
                implausible=tuple(space.get("implausible", ("banana",))),
            )
    return spaces


# ------------------------------------------------------------ running


@dataclass(slots=True)
class SessionOutcome:
    """Everything a session produced."""

    session_id: str
    task: str
    seed: int | None
    finish: Finish
    stats: SessionStats
    answers: list[AnswerRecord]
    executed: list[str]
    scores: dict[str, Any] | None
    drive: DriveResult
    wall_seconds: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def outcome(self) -> str:
        return self.finish.outcome


def default_limits(prepared: PreparedTask) -> Limits:
    """Bounds from the nominal plan: every session ends, also with adversarial percepts."""
    nominal = max(prepared.nominal_length, 20)
    return Limits(max_actions=nominal * 8 + 200, max_replans=nominal * 2 + 50)


def new_core(
    prepared: PreparedTask,
    planner: Planner,
    *,
    journal: JournalSink | None = None,
    limits: Limits | None = None,
    planner_timeout_s: float = 5.0,
) -> SessionCore:
    compiled = prepared.compiled
    replanner = Replanner(
        planner, prepared.world, compiled.domain, compiled.problem, timeout_s=planner_timeout_s
    )
    converter = ScriptConverter(prepared.script, prepared.world)
    return SessionCore(
        prepared.world,
        converter,
        replanner,
        limits=limits or default_limits(prepared),
        journal=journal,
    )


def session_header(
    prepared: PreparedTask,
    *,
    session_id: str,
    seed: int | None,
    planner: str,
    robot: str,
    errors: ErrorModel | None,
    limits: Limits,
    planner_timeout_s: float,
) -> dict[str, Any]:
    return {
        "type": "session",
        "version": JOURNAL_VERSION,
        "session_id": session_id,
        "task": prepared.name,
        "lang": prepared.lang,
        "seed": seed,
        "planner": planner,
        "robot": robot,
        "errors": errors.to_dict() if errors is not None else None,
        "limits": dataclasses.asdict(limits),
        "planner_timeout_s": planner_timeout_s,
        "nominal_plan_length": prepared.nominal_length,
        "started_at": time.time(),
    }


def score(prepared: PreparedTask, answers: Sequence[AnswerRecord]) -> dict[str, Any] | None:
    """The clinical score of the answers (``hriplan.clinical.score_session``)."""
    try:
        from hriplan.clinical import score_session  # type: ignore[attr-defined]
    except ImportError:
        return None
    result = score_session(prepared.compiled, [a.to_dict() for a in answers])
    to_dict = getattr(result, "to_dict", None)
    if callable(to_dict):
        data = to_dict()
        return dict(data) if isinstance(data, Mapping) else {"result": data}
    if isinstance(result, Mapping):
        return dict(result)
    if dataclasses.is_dataclass(result) and not isinstance(result, type):
        return dataclasses.asdict(result)
    return {"result": result}


def end_record(outcome: SessionOutcome) -> dict[str, Any]:
    return {
        "type": "end",
        "outcome": outcome.finish.outcome,
        "reason": outcome.finish.reason,
        "actions": outcome.stats.actions,
        "replans": outcome.stats.replans,
        "answers": [a.to_dict() for a in outcome.answers],
        "scores": outcome.scores,
        "at": time.time(),
    }


def run_simulated(
    prepared: PreparedTask,
    *,
    seed: int,
    planner: Planner | None = None,
    planner_name: str = "builtin",
    errors: ErrorModel | None = None,
    journal: JournalSink | None = None,
    limits: Limits | None = None,
    planner_timeout_s: float = 5.0,
    with_scores: bool = True,
) -> SessionOutcome:
    """One session against the simulated patient, in virtual time."""
    started = time.perf_counter()
    planner = planner or get_planner(planner_name)
    errors = (
        errors if errors is not None else ErrorModel.for_task(prepared.compiled.interaction.name)
    )
    limits = limits or default_limits(prepared)
    sink: JournalSink = journal if journal is not None else NullJournal()
    session_id = uuid.UUID(int=seed & ((1 << 128) - 1), version=4).hex[:12]
    sink.write(
        session_header(
            prepared,
            session_id=session_id,
            seed=seed,
            planner=planner_name,
            robot="sim",
            errors=errors,
            limits=limits,
            planner_timeout_s=planner_timeout_s,
        )
    )
    robot = SimulatedRobot(
        seed, errors, answers=prepared.answer_spaces, horizon=max(10, prepared.nominal_length // 2)
    )
    robot.connect(SessionInfo(session_id=session_id, task=prepared.name, lang=prepared.lang))
    core = new_core(
        prepared, planner, journal=sink, limits=limits, planner_timeout_s=planner_timeout_s
    )
    drive = run_virtual(core, robot)
    outcome = SessionOutcome(
        session_id=session_id,
        task=prepared.name,
        seed=seed,
        finish=drive.finish,
        stats=core.stats,
        answers=list(core.answers),
        executed=[str(step) for step in core.executed],
        scores=score(prepared, core.answers) if with_scores else None,
        drive=drive,
        wall_seconds=time.perf_counter() - started,
    )
    sink.write(end_record(outcome))
    return outcome


async def run_on_backend(
    prepared: PreparedTask,
    backend: RobotBackend,
    *,
    planner: Planner | None = None,
    planner_name: str = "builtin",
    journal: JournalSink | None = None,
    limits: Limits | None = None,
    planner_timeout_s: float = 5.0,
    session_id: str | None = None,
) -> SessionOutcome:
    """One session against a real-time back end (console, tablet, ROS 2, NAOqi…).

    ``RobotError`` from ``connect`` (robot absent) propagates: nothing was started.
    """
    started = time.perf_counter()
    planner = planner or get_planner(planner_name)
    limits = limits or default_limits(prepared)
    sink: JournalSink = journal if journal is not None else NullJournal()
    session_id = session_id or uuid.uuid4().hex[:12]
    await backend.connect(
        SessionInfo(session_id=session_id, task=prepared.name, lang=prepared.lang)
    )
    sink.write(
        session_header(
            prepared,
            session_id=session_id,
            seed=None,
            planner=planner_name,
            robot=getattr(backend, "name", type(backend).__name__),
            errors=None,
            limits=limits,
            planner_timeout_s=planner_timeout_s,
        )
    )
    core = new_core(
        prepared, planner, journal=sink, limits=limits, planner_timeout_s=planner_timeout_s
    )
    try:
        drive = await run_realtime(core, backend)
    finally:
        await backend.close()
    outcome = SessionOutcome(
        session_id=session_id,
        task=prepared.name,
        seed=None,
        finish=drive.finish,
        stats=core.stats,
        answers=list(core.answers),
        executed=[str(step) for step in core.executed],
        scores=score(prepared, core.answers),
        drive=drive,
        wall_seconds=time.perf_counter() - started,
    )
    sink.write(end_record(outcome))
    return outcome
