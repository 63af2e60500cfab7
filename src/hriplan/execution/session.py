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
    ScriptConverter,
    default_judge,
)
from hriplan.execution.drivers import DriveResult, run_realtime, run_virtual
from hriplan.execution.executor import (
    AnswerRecord,
    Converter,
    Finish,
    Limits,
    SessionCore,
    SessionStats,
)
from hriplan.execution.journal import (
    JOURNAL_VERSION,
    JournalSink,
    NullJournal,
    RobotClockJournal,
)
from hriplan.execution.replanning import PlanRepair, Replanner
from hriplan.execution.world import World, external_atoms
from hriplan.model.answers import kind_of, language, speech_grammar
from hriplan.model.compiler import CompiledTask, compile_task
from hriplan.model.interaction import CommunicativeAct
from hriplan.model.judge import AnswerContext, Judgement, judge_answer, learned_targets
from hriplan.model.taskfile import DEFAULT_SIMULATION, SimRates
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
from hriplan.robots.sim import (
    REQUIRED_DISTANCE_M,
    AnswerSpace,
    ErrorModel,
    PatientTraits,
    SimulatedRobot,
)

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
    acts: dict[str, ActScript] = {}
    for act in interaction.all_acts():
        answer = act.answer
        options: tuple[Option, ...] = ()
        answer_type = "text"
        timeout = DEFAULT_LISTEN_TIMEOUT_S
        widget, bounds = "text", None
        grammar: tuple[tuple[str, str], ...] = ()
        if answer is not None:
            answer_type = answer.type
            kind = kind_of(answer.type)
            shown = kind.widget(answer, lang)
            widget = shown.kind
            options = tuple(Option(value, text) for value, text in shown.buttons)
            if shown.low is not None and shown.high is not None:
                bounds = (shown.low, shown.high)
            grammar = speech_grammar(answer, lang)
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
            widget=widget,
            bounds=bounds,
            grammar=grammar,
            grammar_exact=answer_type != "option",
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
        "skip": "skip_requested",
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
    now: dt.time = field(default_factory=lambda: _minute(dt.datetime.now().time()))
    """The simulated session's clock (time-of-day items); real sessions judge by the wall
    clock unless ``prepare`` was given ``now``."""
    errors: ErrorModel = field(default_factory=ErrorModel)
    """The simulated patient of the task file's ``simulation:`` section."""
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
    now: dt.time | None = None,
) -> PreparedTask:
    """Compile ``task`` (shipped name or path), ground it, plan its nominal flow.

    ``now`` fixes the clock time-of-day items are judged against (a replay passes the
    recorded one); without it real sessions use the wall clock."""
    started = time.perf_counter()
    return prepare_compiled(
        compile_task(task, lang),
        name=str(task),
        lang=lang,
        planner=planner,
        today=today,
        place=place or DEFAULT_PLACE,
        now=now,
        clock=now or _minute(dt.datetime.now().time()),
        planner_timeout_s=planner_timeout_s,
        started=started,
    )


def prepare_compiled(
    compiled: CompiledTask,
    *,
    name: str,
    lang: str,
    planner: Planner | None,
    today: dt.date | None,
    place: Mapping[str, str],
    now: dt.time | None,
    clock: dt.time,
    planner_timeout_s: float,
    started: float,
) -> PreparedTask:
    """Ground a compiled task and plan its nominal flow (``prepare`` after compiling).

    ``now`` is the clock the judge reads (``None``: the wall clock), ``clock`` the simulated
    session's; ``started`` is when the preparation began (``time.perf_counter()``)."""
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
    judge = ModelJudge(compiled, lang, today=today, place=place, now=now)
    script = script_from_compiled(compiled, lang, judge)
    prepared = PreparedTask(
        name=name,
        lang=lang,
        compiled=compiled,
        world=world,
        script=script,
        answer_spaces=answer_spaces(compiled, lang, judge.today, judge.place, clock),
        today=judge.today,
        place=judge.place,
        now=clock,
        errors=error_model_for(compiled),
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
        now: dt.time | None = None,
    ) -> None:
        self.compiled = compiled
        self.lang = lang
        self.today = today or dt.date.today()
        self.place = dict(place or {})
        self.now = now
        self._targets = learning_targets(compiled, lang)

    def at(self, now: dt.time) -> ModelJudge:
        """The same judge with the clock fixed at ``now`` (simulated sessions, replays)."""
        fixed = ModelJudge(self.compiled, self.lang, today=self.today, place=self.place, now=now)
        return fixed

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
            now=self.now,
        )
        try:
            verdict = judge_answer(model_act, raw, context)
        except Exception as error:  # a judging bug must not crash the session
            failed = f"judge failed: {type(error).__name__}: {error}"
            return Judgement(False, False, raw, 0.0, failed)
        extra: tuple[tuple[str, object], ...] = ()
        if isinstance(percept, PoseObserved):
            extra += (("wrong_arms", list(percept.wrong_arms)),)
        if isinstance(percept, StageDetected):
            extra += (("elapsed_s", percept.elapsed_s),)
        return dataclasses.replace(verdict, extra=verdict.extra + extra) if extra else verdict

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


def _minute(moment: dt.time) -> dt.time:
    return dt.time(moment.hour, moment.minute)


def learning_targets(compiled: CompiledTask, lang: str) -> dict[str, tuple[object, ...]]:
    """What each learning trial asks to learn (words, parts), by ``component.act``."""
    targets: dict[str, tuple[object, ...]] = {}
    for act in compiled.interaction.all_acts():
        learned = learned_targets(act.answer, lang)
        if learned:
            targets[act.qualified_id] = learned
    return targets


def answer_spaces(
    compiled: CompiledTask,
    lang: str,
    today: dt.date,
    place: Mapping[str, str],
    now: dt.time | None = None,
) -> dict[str, AnswerSpace]:
    """What the simulated patient may say to each question, in ``lang``: right answers (from
    the same ground truth the judge uses), plausible wrong ones and implausible ones, drawn
    from each act's answer kind. Closed items with no right answer get only implausible
    ones; the patient picks their options with its ability."""
    spaces: dict[str, AnswerSpace] = {}
    previous: dict[str, object] = {}  # right values so far (a serial subtraction goes on)
    targets = learning_targets(compiled, lang)
    for act in compiled.interaction.all_acts():
        answer = act.answer
        if act.kind == "hint" or not act.requires_response:
            continue
        if answer is None:  # any answer will do: something said in the session's language
            spaces[act.name] = AnswerSpace(correct=(language(lang).unsure,), implausible=())
            continue
        kind = kind_of(answer.type)
        if kind.expect != "answer":
            continue  # stages and poses: the simulated robot's sensors answer them
        context = AnswerContext(today=today, place=place, lang=lang, previous=dict(previous),
                                targets=targets, now=now)  # fmt: skip
        sim = kind.simulate(answer, act, context)
        if sim.correct:
            verdict = judge_answer(act, sim.correct[0], context)
            if verdict.correct:
                previous[act.qualified_id] = verdict.value
        closed = kind.widget(answer, lang).kind == "buttons" and answer.correct is None
        spaces[act.name] = AnswerSpace(
            correct=() if closed else tuple(str(a) for a in sim.correct),
            plausible=() if closed else tuple(str(a) for a in sim.wrong),
            implausible=tuple(str(a) for a in sim.implausible),
        )
    return spaces


def _rates(rates: SimRates) -> dict[str, float]:
    names = {
        "no_answer": "no_answer",
        "wrong": "wrong_answer",
        "implausible": "implausible",
        "wrong_pose": "wrong_pose",
        "overshoot": "overshoot",
        "stage_missed": "stage_miss",
    }
    return {names[k]: v for k, v in rates.model_dump().items() if v is not None}


def error_model_for(compiled: CompiledTask) -> ErrorModel:
    """The simulated patient of the task file's ``simulation:`` section (the default one for
    a task without it): task-wide rates, per answer kind, per component (its acts)."""
    spec = compiled.task.simulation or DEFAULT_SIMULATION
    by_act: dict[str, dict[str, float]] = {}
    for component in compiled.interaction.components:
        rates = spec.components.get(component.id)
        if rates is not None:
            for act in component.acts:
                by_act[act.name] = _rates(rates)
    return ErrorModel(
        person_lost=spec.person_lost,
        no_answer=spec.no_answer,
        wrong_answer=spec.wrong,
        implausible=spec.implausible,
        stage_miss=dict(spec.stage_missed),
        overshoot=spec.overshoot,
        wrong_pose=spec.wrong_pose,
        confirm_no=spec.confirm_no,
        patient_returns=spec.patient_returns,
        by_kind={kind: _rates(rates) for kind, rates in spec.kinds.items()},
        by_act=by_act,
    )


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
    script: InteractionScript | None = None,
    converter: Converter | None = None,
) -> SessionCore:
    """The executor of one session of ``prepared``; ``converter`` replaces the script's
    (a task-specific domain maps its own actions onto the general roles)."""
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
    return SessionCore(
        prepared.world,
        converter or ScriptConverter(script or prepared.script, prepared.world),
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
        "now": prepared.now.isoformat(timespec="minutes"),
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
            errors = extra.get("errors")
            judgement = ModelJudgement(
                bool(record.plausible),
                bool(record.correct),
                record.value,
                float(extra.get("points", 0.0) or 0.0),
                str(extra.get("detail", "")),
                int(errors) if isinstance(errors, int | float) else None,
            )
            elapsed = extra.get("elapsed_s")
            recorded[qualified] = RecordedAnswer(
                raw=record.value,
                judgement=judgement,
                attempts=attempts[qualified],
                time_s=float(elapsed) if isinstance(elapsed, int | float) else None,
            )
        context = AnswerContext(
            today=prepared.today, place=prepared.place, lang=prepared.lang, now=prepared.now
        )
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


def simulated_session_id(seed: int) -> str:
    """The session id of a simulated session: derived from its seed, so reruns agree."""
    return uuid.UUID(int=seed & ((1 << 128) - 1), version=4).hex[:12]


def simulated_robot(
    prepared: PreparedTask,
    seed: int,
    errors: ErrorModel,
    *,
    traits: PatientTraits | None = None,
    plan_length: int | None = None,
) -> SimulatedRobot:
    """The task's simulated patient for ``seed`` (not yet connected); ``plan_length``
    (default: the nominal plan's) sets the horizon over which its events fall."""
    length = prepared.nominal_length if plan_length is None else plan_length
    return SimulatedRobot(
        seed,
        errors,
        answers=prepared.answer_spaces,
        horizon=max(10, length // 2),
        behaviors=frozenset(b.command for b in prepared.script.behaviors.values()),
        traits=traits,
    )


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
    traits: PatientTraits | None = None,
    header_extra: Mapping[str, Any] | None = None,
    robot_clock: bool = False,
) -> SessionOutcome:
    """One session against the simulated patient (with hidden ``traits``, if any), in
    virtual time; ``header_extra`` adds fields to the journal's session record;
    ``robot_clock`` stamps the virtual clock on the journal (``RobotClockJournal``; always
    for a patient with traits) so a profile can learn how long answers took."""
    started = time.perf_counter()
    planner = planner or get_planner(planner_name)
    errors = errors if errors is not None else prepared.errors
    limits = limits or default_limits(prepared)
    sink: JournalSink = journal if journal is not None else NullJournal()
    session_id = simulated_session_id(seed)
    header = session_header(
        prepared,
        session_id=session_id,
        seed=seed,
        planner=planner_name,
        robot="sim",
        errors=errors,
        limits=limits,
        planner_timeout_s=planner_timeout_s,
    )
    sink.write({**header, **(header_extra or {})})
    robot = simulated_robot(prepared, seed, errors, traits=traits)
    if robot_clock or robot.traits is not None:  # the journal tells how long answers took
        sink = RobotClockJournal(sink, robot.now)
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
        script=_at_sim_clock(prepared),
    )
    drive = run_virtual(core, robot)
    outcome = outcome_of(
        prepared,
        core,
        drive,
        session_id=session_id,
        seed=seed,
        started=started,
        with_scores=with_scores,
    )
    sink.write(end_record(outcome))
    return outcome


def outcome_of(
    prepared: PreparedTask,
    core: SessionCore,
    drive: DriveResult,
    *,
    session_id: str,
    seed: int | None,
    started: float,
    with_scores: bool = True,
) -> SessionOutcome:
    """What a driven session came to (``started``: its ``time.perf_counter()`` start)."""
    return SessionOutcome(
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


def judge_by_clock(core: SessionCore, today: dt.date, now: dt.time | None) -> None:
    """From here on, ``core`` judges date and time-of-day answers by ``today`` and ``now``
    (``None``: the wall clock at each answer): a session resumed later is judged by the
    date and time of its resumption, not of its start."""
    converter = core.converter
    if not isinstance(converter, ScriptConverter):
        return
    judge = converter.script.judge
    if isinstance(judge, ModelJudge):
        fresh = ModelJudge(judge.compiled, judge.lang, today=today, place=judge.place, now=now)
        converter.script = dataclasses.replace(converter.script, judge=fresh)


def _at_sim_clock(prepared: PreparedTask) -> InteractionScript:
    """The script judging time of day by the simulated session's clock."""
    judge = prepared.script.judge
    if isinstance(judge, ModelJudge) and judge.now is None:
        return dataclasses.replace(prepared.script, judge=judge.at(prepared.now))
    return prepared.script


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
    outcome = outcome_of(prepared, core, drive, session_id=session_id, seed=None, started=started)
    sink.write(end_record(outcome))
    return outcome
