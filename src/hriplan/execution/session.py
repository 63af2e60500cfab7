"""Sessions end to end: compile a task, ground it once, run it against a robot.

``prepare(task, lang, planner)`` does everything that does not depend on the
patient (compile, ground with the external atoms marked as possibly true,
build the converter's script) once; ``run_simulated`` / ``run_realtime`` then
run one session each, writing a journal and returning a ``SessionOutcome``.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import re
import time
import uuid
from collections.abc import Callable, Mapping, Sequence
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
from hriplan.execution.replanning import PlanRepair, Replanner
from hriplan.execution.world import World, external_atoms
from hriplan.model.compiler import CompiledTask, compile_task, normalize_texts
from hriplan.model.interaction import CommunicativeAct
from hriplan.model.judge import AnswerContext, judge_answer, target_words
from hriplan.planner.api import Plan, Planner
from hriplan.planner.backends import get_planner
from hriplan.planner.grounding import ground
from hriplan.planner.task import State
from hriplan.robots.base import (
    AnswerGiven,
    Expect,
    Option,
    Percept,
    PoseObserved,
    RobotBackend,
    SessionInfo,
    StageDetected,
)
from hriplan.robots.sim import REQUIRED_DISTANCE_M, AnswerSpace, ErrorModel, SimulatedRobot

#: Walking further than the line by more than this counts as an overshoot (m).
DISTANCE_TOLERANCE_M = 0.25

#: Where the simulated session takes place (ground truth of orientation-to-place items).
DEFAULT_PLACE: Mapping[str, str] = {
    "country": "Spain",
    "region": "Andalusia",
    "city": "Malaga",
    "building": "Regional Hospital",
    "floor": "second",
}

#: Listen timeout (s) for an act whose task file gives none.
DEFAULT_LISTEN_TIMEOUT_S = 15.0


# ------------------------------------------------------------ preparation


def _expect_of(answer_type: str) -> Expect:
    if answer_type in {"detection", "motor", "drawing"}:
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
            target=_target_of(compiled, act),
            listen_timeout_s=timeout,
            details=_details_of(act),
            behavior=act.behavior,
            requires_plausible=act.requires_plausible,
            requires_correct=act.requires_correct,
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
    component_at = {
        int(c.position): c.name for c in interaction.components if c.alternative_for is None
    }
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


_AUTO_ACT_ID = re.compile(r"[a-z]\d+$")


def _target_of(compiled: CompiledTask, act: CommunicativeAct) -> str:
    """The stage or pose a sensing act looks for: its own id, or its component's id
    when the act's id was generated (``a1``)."""
    if _AUTO_ACT_ID.fullmatch(act.id):
        return compiled.component(act.name).id
    return act.id


def _details_of(act: CommunicativeAct) -> tuple[tuple[str, str], ...]:
    """A pose's target angles, tolerance and hold time, for robots that judge poses."""
    pose = act.answer.pose if act.answer is not None else None
    if pose is None:
        return ()
    pairs = [(f"{side}.{joint}", f"{angle:g}") for side in ("left", "right")
             for joint, angle in getattr(pose, side).model_dump().items()]  # fmt: skip
    pairs += [("hold_s", f"{pose.hold_s:g}"), ("tolerance_deg", f"{pose.tolerance_deg:g}")]
    return tuple(sorted(pairs))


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
    today: dt.date = field(default_factory=dt.date.today)
    place: Mapping[str, str] = field(default_factory=dict)
    plan_repair: PlanRepair | None = None  # shared by the task's sessions (plan caches)

    @property
    def nominal_length(self) -> int:
        return len(self.nominal_plan)


def prepare(
    task: str,
    lang: str = "en",
    planner: Planner | None = None,
    *,
    today: dt.date | None = None,
    place: Mapping[str, str] | None = None,
    planner_timeout_s: float = 5.0,
) -> PreparedTask:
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
    judge = ModelJudge(compiled, lang, today=today, place=place or DEFAULT_PLACE)
    script = script_from_compiled(compiled, lang, judge)
    prepared = PreparedTask(
        name=str(task),
        lang=lang,
        compiled=compiled,
        world=world,
        script=script,
        answer_spaces=_answer_spaces(compiled, lang, judge.today, judge.place),
        today=judge.today,
        place=judge.place,
        prepare_seconds=time.perf_counter() - started,
    )
    prepared.plan_repair = PlanRepair(world)
    replanner = Replanner(
        planner or get_planner("builtin"), world, domain, problem, timeout_s=planner_timeout_s
    )
    episode = replanner.plan(world.initial_state, "nominal plan")
    if episode.result.solved and episode.result.plan is not None:
        prepared.nominal_plan = episode.result.plan
        prepared.nominal_planning_s = episode.seconds
    return prepared


class ModelJudge:
    """Judges percepts with the model's ``judge_answer`` (one set of rules for every robot).

    ``today`` and ``place`` are the ground truth of orientation questions; both are
    written to the journal so that a replay judges exactly as the session did.
    """

    def __init__(
        self,
        compiled: CompiledTask,
        lang: str,
        *,
        today: dt.date | None = None,
        place: Mapping[str, str] | None = None,
    ) -> None:
        self.compiled = compiled
        self.lang = lang
        self.today = today or dt.date.today()
        self.place = dict(place or {})
        self._targets = {
            act.qualified_id: target_words(act.answer, lang)
            for act in compiled.interaction.all_acts()
            if act.answer is not None
            and act.answer.correct is not None
            and act.answer.correct.words is not None
        }

    def __call__(
        self, act: ActScript, percept: Percept, history: Sequence[AnswerRecord]
    ) -> Judgement:
        model_act = self.compiled.act(act.act)
        raw = self._raw(model_act, percept)
        previous = {  # earlier usable answers (serial subtraction counts from them)
            self.compiled.act(r.act).qualified_id: r.value
            for r in history
            if r.value is not None and r.plausible
        }
        context = AnswerContext(
            today=self.today,
            place=self.place,
            lang=self.lang,
            previous=previous,
            targets=self._targets,
            attempt=1 + sum(1 for r in history if r.act == act.act),
        )
        try:
            verdict = judge_answer(model_act, raw, context)
        except Exception as error:  # a judging bug must not crash the session
            return Judgement(
                raw, False, False, (("detail", f"judge failed: {type(error).__name__}: {error}"),)
            )
        details: tuple[tuple[str, object], ...] = (("detail", verdict.detail),)
        if isinstance(percept, PoseObserved):
            details += (("wrong_arms", list(percept.wrong_arms)),)
        if isinstance(percept, StageDetected):
            details += (("elapsed_s", percept.elapsed_s),)
        return Judgement(verdict.value, verdict.plausible, verdict.correct, details, verdict.points)

    @staticmethod
    def _raw(act: CommunicativeAct, percept: Percept) -> object:
        """The percept in the form the model's judge reads."""
        if isinstance(percept, StageDetected):
            overshoot = percept.distance_m is not None and percept.distance_m > (
                REQUIRED_DISTANCE_M + DISTANCE_TOLERANCE_M
            )
            return {
                "detected": True,
                "seconds": percept.elapsed_s,
                "overshoot": overshoot,
                "distance_m": percept.distance_m,
            }
        if isinstance(percept, PoseObserved):
            pose = act.answer.pose if act.answer is not None else None
            if pose is None:
                return {"left": {}, "right": {}, "held_s": percept.hold_s}
            off = pose.tolerance_deg + 10.0
            observed: dict[str, object] = {}
            for side in ("left", "right"):
                target = getattr(pose, side).model_dump()
                wrong = side in percept.wrong_arms or (
                    not percept.correct and not percept.wrong_arms
                )
                observed[side] = {j: a + (off if wrong else 0.0) for j, a in target.items()}
            # the robot's verdict says whether the pose was held long enough
            observed["held_s"] = max(percept.hold_s, pose.hold_s) if percept.correct else 0.0
            return observed
        if isinstance(percept, AnswerGiven):
            return percept.value
        return None


_MONTH_NAMES = {
    "en": "january february march april may june july august september october november december",
    "es": "enero febrero marzo abril mayo junio julio agosto septiembre octubre noviembre "
    "diciembre",
}
_WEEKDAY_NAMES = {
    "en": "monday tuesday wednesday thursday friday saturday sunday",
    "es": "lunes martes miércoles jueves viernes sábado domingo",
}
_SEASON_NAMES = {
    "en": {"spring": "spring", "summer": "summer", "autumn": "autumn", "winter": "winter"},
    "es": {"spring": "primavera", "summer": "verano", "autumn": "otoño", "winter": "invierno"},
}


def _answer_spaces(
    compiled: CompiledTask, lang: str, today: dt.date, place: Mapping[str, str]
) -> dict[str, AnswerSpace]:
    """What the simulated patient may say to each open question: right answers (from the
    same ground truth the judge uses), plausible wrong ones, and off-topic ones."""
    spaces: dict[str, AnswerSpace] = {}
    chain: dict[str, float] = {}  # serial subtraction: the right value of each act
    for act in compiled.interaction.all_acts():
        answer = act.answer
        if answer is None or answer.options or act.kind == "hint":
            continue
        correct_spec = answer.correct
        right: list[str] = []
        wrong: list[str] = []
        kind = answer.type
        months = _MONTH_NAMES.get(lang, _MONTH_NAMES["en"]).split()
        weekdays = _WEEKDAY_NAMES.get(lang, _WEEKDAY_NAMES["en"]).split()
        if correct_spec is not None and correct_spec.today is not None:
            which = correct_spec.today
            if which == "year":
                right, wrong = [str(today.year)], [str(today.year - 3), str(today.year + 1)]
            elif which == "month":
                right = [months[today.month - 1]]
                wrong = [months[(today.month + 4) % 12]]
            elif which == "weekday":
                right = [weekdays[today.weekday()]]
                wrong = [weekdays[(today.weekday() + 3) % 7]]
            elif which == "day_of_month":
                right, wrong = [str(today.day)], [str(today.day % 28 + 1)]
            else:
                from hriplan.model.judge import season_of

                names = _SEASON_NAMES.get(lang, _SEASON_NAMES["en"])
                season = season_of(today)
                right = [names[season]]
                wrong = [name for key, name in names.items() if key != season][:1]
        elif correct_spec is not None and correct_spec.place is not None:
            value = place.get(correct_spec.place)
            right = [value] if value else []
            wrong = ["Atlantis"]
        elif correct_spec is not None and correct_spec.previous_minus is not None:
            base: float | None = correct_spec.start
            if correct_spec.previous_act is not None:
                key = correct_spec.previous_act
                key = key if "." in key else f"{act.qualified_id.split('.')[0]}.{key}"
                base = chain.get(key, base)
            if base is not None:
                value_now = base - correct_spec.previous_minus
                chain[act.qualified_id] = value_now
                right = [f"{value_now:g}"]
                wrong = [f"{value_now - 1:g}"]
        elif correct_spec is not None and correct_spec.words is not None:
            targets = list(target_words(answer, lang))
            right = [" ".join(targets)]
            wrong = [" ".join(targets[:-1])] if len(targets) > 1 else ["tree"]
        elif correct_spec is not None and correct_spec.recall_of is not None:
            key = correct_spec.recall_of
            key = key if "." in key else f"{act.qualified_id.split('.')[0]}.{key}"
            source = next(
                (a for a in compiled.interaction.all_acts() if a.qualified_id == key), None
            )
            targets = list(target_words(source.answer, lang)) if source is not None else []
            right = [" ".join(targets)] if targets else []
            wrong = [" ".join(targets[:1])] if targets else []
        elif correct_spec is not None and correct_spec.any_of is not None:
            values = correct_spec.any_of
            listed = (
                values if isinstance(values, list) else values.get(lang) or values.get("en", [])
            )
            right = [str(v) for v in listed]
            wrong = ["something else"]
        elif correct_spec is not None and correct_spec.reversed_word is not None:
            word = correct_spec.reversed_word
            target = word if isinstance(word, str) else word.get(lang) or word.get("en", "")
            right, wrong = [" ".join(target[::-1])], [" ".join(target)]
        elif correct_spec is not None and correct_spec.value is not None:
            right, wrong = [str(correct_spec.value)], ["0"]
        elif kind == "sentence":
            right = ["The sun is shining today", "I like to walk in the park"]
            wrong = ["Sun"]
        elif kind == "yes_no":
            right = ["yes", "no"]
        elif kind in {"number", "year", "day_of_month"}:
            right = ["3"]
        else:
            right = ["I think so"]
        if right or wrong:
            spaces[act.name] = AnswerSpace(
                correct=tuple(right), plausible=tuple(wrong), implausible=("banana split",)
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
    repair: bool = True,
    use_cached_plan: bool = False,
    plan_observer: Callable[[State, Plan, str], None] | None = None,
) -> SessionCore:
    compiled = prepared.compiled
    replanner = Replanner(
        planner,
        prepared.world,
        compiled.domain,
        compiled.problem,
        timeout_s=planner_timeout_s,
        repair=repair,
        plan_repair=prepared.plan_repair,
    )
    converter = ScriptConverter(prepared.script, prepared.world)
    return SessionCore(
        prepared.world,
        converter,
        replanner,
        limits=limits or default_limits(prepared),
        journal=journal,
        initial_plan=prepared.nominal_plan if use_cached_plan and prepared.nominal_plan else None,
        plan_observer=plan_observer,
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
        "today": prepared.today.isoformat(),
        "place": dict(prepared.place),
        "started_at": time.time(),
    }


def score(prepared: PreparedTask, answers: Sequence[AnswerRecord]) -> dict[str, Any] | None:
    """The clinical score of a session's answers (``hriplan.clinical.score_session``).

    Each act is scored on its last usable answer (a changed answer replaces the first),
    with the judgement made during the session and the number of attempts; sensed stages
    carry their time (Timed Up & Go). A scoring failure is reported, never raised.
    """
    try:
        from hriplan.clinical import RecordedAnswer, score_session
        from hriplan.model.judge import Judgement as ModelJudgement
    except ImportError:
        return None
    compiled = prepared.compiled
    recorded: dict[str, Any] = {}
    attempts: dict[str, int] = {}
    try:
        for record in answers:
            qualified = compiled.act(record.act).qualified_id
            attempts[qualified] = attempts.get(qualified, 0) + 1
            extra = dict(record.extra)
            if record.value is None:
                if qualified not in recorded:
                    recorded[qualified] = RecordedAnswer(raw=None, attempts=attempts[qualified])
                continue
            judgement = ModelJudgement(
                bool(record.plausible),
                bool(record.correct),
                record.value,
                float(extra.get("points", 0.0) or 0.0),
                str(extra.get("detail", "")),
            )
            elapsed = extra.get("elapsed_s")
            recorded[qualified] = RecordedAnswer(
                raw=record.value,
                judgement=judgement,
                attempts=attempts[qualified],
                time_s=float(elapsed) if isinstance(elapsed, int | float) else None,
            )
        context = AnswerContext(today=prepared.today, place=prepared.place, lang=prepared.lang)
        report = score_session(compiled, recorded, context=context, lang=prepared.lang)
    except Exception as error:  # a scoring bug must not lose a finished session
        return {"error": f"scoring failed: {type(error).__name__}: {error}"}
    data = dataclasses.asdict(report)
    data["summary"] = report.summary()
    return data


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
    repair: bool = True,
    use_cached_plan: bool = False,
    plan_observer: Callable[[State, Plan, str], None] | None = None,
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
        seed,
        errors,
        answers=prepared.answer_spaces,
        horizon=max(10, prepared.nominal_length // 2),
        behaviors=frozenset(b.command for b in prepared.script.behaviors.values()),
    )
    robot.connect(SessionInfo(session_id=session_id, task=prepared.name, lang=prepared.lang))
    core = new_core(
        prepared,
        planner,
        journal=sink,
        limits=limits,
        planner_timeout_s=planner_timeout_s,
        repair=repair,
        use_cached_plan=use_cached_plan,
        plan_observer=plan_observer,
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
