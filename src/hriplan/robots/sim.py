"""A simulated robot and patient in virtual time, with the paper's error model.

The paper (§4.1) simulated its sessions with: a 10 % chance per run that the
robot loses track of the patient; for the Barthel index and the MMSE a 30 %
chance that an answer is not given or not received; for Get Up & Go the
patient not detected near the chair (10 %), not detected seated (20 %), and
walking more than the required distance (10 %); for rehabilitation 20 % of
poses performed wrongly. Those settings are data: each shipped task file's
``simulation:`` section, which ``execution.session.error_model_for`` turns into
an ``ErrorModel``; every probability can be changed.

The patient is seeded: the same seed and the same commands give the same
percepts. Answers to closed items are drawn from the item's options with a
per-patient bias (an "ability" drawn once per session), so scores vary the way
real patients' do; answers to open items come from an ``AnswerSpace`` per act
(correct, plausible but wrong, implausible).
"""

from __future__ import annotations

import dataclasses
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hriplan.robots.base import (
    CANCELLED,
    AnswerGiven,
    BatteryLow,
    BatteryOk,
    CallSupervisor,
    ClearScreen,
    Command,
    DoctorRequested,
    Done,
    Expect,
    Failed,
    Listen,
    NoAnswer,
    Option,
    Percept,
    PersonDetected,
    PersonLost,
    PoseObserved,
    ResponseChangeRequested,
    Resumed,
    RobotFault,
    RunBehavior,
    Say,
    SessionInfo,
    ShowOptions,
    StageDetected,
    StopPressed,
    UnknownPercept,
)

#: Behaviour command an adapted act runs before it is said (``hriplan.adaptation``).
ADAPT_BEHAVIOR = "adapt"

#: Behaviour names the simulator knows; any other gets ``Failed``.
KNOWN_BEHAVIORS = frozenset(
    {
        "configure",
        "call_patient",
        "call_doctor",
        "wait_charge",
        "ignore",
        "show_video",
        "adopt_pose",
        "point_wrong_arm",
        "mirror_pose",
        "praise",
        "farewell",
        "pause",
        "none",
        "call_supervisor",
        "request_charge",
        "point_at_arm",
        "mirror_correction",
        "demonstrate_pose",
        ADAPT_BEHAVIOR,
    }
)

#: Virtual seconds from an interrupting event to the robot having stopped (cancel).
CANCEL_LATENCY_S = 0.2

#: Events the random injection (``ErrorModel.event_hazard``) picks from, with weights.
INJECTABLE_EVENTS: tuple[tuple[str, float], ...] = (
    ("person_lost", 3.0),
    ("battery_low", 1.0),
    ("stop", 1.0),
    ("doctor_requested", 1.0),
    ("response_change", 1.0),
    ("unknown", 1.0),
    ("robot_fault", 0.5),
    ("person_detected", 0.5),
)


@dataclass(frozen=True, slots=True)
class ErrorModel:
    """Probabilities of everything that can go wrong; all configurable.

    ``person_lost`` is per session (the paper's 10 %: the patient leaves once,
    at a random command); ``no_answer``, ``wrong_answer`` and ``implausible``
    are per ``Listen`` for an answer; ``stage_miss`` per Get Up & Go stage;
    ``overshoot`` the chance the walked distance exceeds the line (stages named with
    ``walk``, ``line``…); a ``stage_miss`` key also covers stages whose name contains it;
    ``wrong_pose`` per pose attempt; ``event_hazard`` the per-command chance of
    a random extra event (soak tests); ``patient_returns`` the chance the
    patient comes back when called; ``confirm_no`` the chance the patient does
    not confirm an answer. ``by_kind`` (answer type -> rates) and ``by_act`` (act -> rates)
    override ``no_answer``, ``wrong_answer``, ``implausible``, ``wrong_pose``, ``overshoot``
    and ``stage_miss`` for some questions.

    The numbers come from the task file's ``simulation:`` section (the paper's §4.1
    settings are in the shipped task files); see ``hriplan.execution.session``.
    """

    person_lost: float = 0.10
    no_answer: float = 0.0
    wrong_answer: float = 0.0
    implausible: float = 0.0
    stage_miss: Mapping[str, float] = field(default_factory=dict)
    overshoot: float = 0.0
    wrong_pose: float = 0.0
    confirm_no: float = 0.0
    patient_returns: float = 1.0
    event_hazard: float = 0.0
    by_kind: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    by_act: Mapping[str, Mapping[str, float]] = field(default_factory=dict)

    def rate(self, name: str, act_id: str = "", answer_type: str = "") -> float:
        """Probability ``name`` (a field) for the act ``act_id`` of kind ``answer_type``: the
        act's own rate (``by_act``), else its kind's (``by_kind``), else the task-wide one."""
        for table, key in ((self.by_act, act_id), (self.by_kind, answer_type)):
            rates = table.get(key)
            if rates is not None and name in rates:
                return float(rates[name])
        value = getattr(self, name)
        return float(value) if isinstance(value, int | float) else 0.0

    def replace(self, **changes: Any) -> ErrorModel:
        """A copy with some probabilities changed (unknown names: ``TypeError``)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["stage_miss"] = dict(self.stage_miss)
        data["by_kind"] = {k: dict(v) for k, v in self.by_kind.items()}
        data["by_act"] = {k: dict(v) for k, v in self.by_act.items()}
        return data

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> ErrorModel:
        values = dict(data)
        values["stage_miss"] = dict(values.get("stage_miss", {}))
        for table in ("by_kind", "by_act"):
            values[table] = {k: dict(v) for k, v in (values.get(table) or {}).items()}
        return ErrorModel(**values)


@dataclass(frozen=True, slots=True)
class PatientTraits:
    """Hidden traits of a simulated patient (the adaptation evaluation's population).

    All default to "no trait": a robot given ``PatientTraits()`` or none behaves exactly as
    without (the trait draws use their own random stream, never the patient's). ``hearing``
    is the chance a question said at normal volume is not understood (a third of the
    time for a louder or slower voice; a patient offered the tablet first reads and taps
    instead; one who did not understand taps a shown button 40 % of the time, says "pardon?"
    30 %, and stays silent until the listen ends 30 %); ``slow`` makes
    answers take 6-24 s, their whole response time (a shorter listen times out, and no
    listen outlasts its timeout); ``tablet_averse`` the chance a patient
    offered the tablet first does not use it; ``wander`` a per-command chance of walking
    away (called back sooner, the patient comes back quicker). Only a robot with traits
    reports answer channels (``speech`` / ``touch``), as a real tablet and microphone do."""

    hearing: float = 0.0
    slow: bool = False
    tablet_averse: float = 0.0
    wander: float = 0.0

    @property
    def any(self) -> bool:
        return bool(self.hearing or self.slow or self.tablet_averse or self.wander)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True, slots=True)
class AnswerSpace:
    """What a patient may answer to an act, in the session's language (the model's
    answer kinds write it): right answers, plausible wrong ones, and implausible ones
    (noise, off-topic, "I don't know")."""

    correct: tuple[str, ...] = ()
    plausible: tuple[str, ...] = ()
    implausible: tuple[str, ...] = ()


#: Stages whose detection measures the walked distance (where an overshoot can happen).
OVERSHOOT_STAGE_WORDS = ("walk", "line", "3m", "distance")

#: Distance (m) the Get Up & Go patient must walk.
REQUIRED_DISTANCE_M = 3.0


class SimulatedRobot:
    """A robot and a patient in virtual time (implements ``VirtualRobot``).

    It can run the standard behaviours (``KNOWN_BEHAVIORS``) and those in
    ``behaviors`` (the task's own); any other name gets ``Failed``.
    """

    name = "sim"

    def __init__(
        self,
        seed: int = 0,
        errors: ErrorModel | None = None,
        *,
        answers: Mapping[str, AnswerSpace] | None = None,
        horizon: int = 60,
        behaviors: frozenset[str] | None = None,
        traits: PatientTraits | None = None,
    ) -> None:
        self.seed = seed
        self.traits = traits if traits is not None and traits.any else None
        # the traits' own stream: the patient's draws stay those of a robot without traits
        self._trait_rng = random.Random(f"traits:{seed}")
        self._adapted: dict[str, dict[str, str]] = {}  # act → settings of its adapt behaviour
        self._shown: set[str] = set()  # acts whose options are on the screen
        self._listens: dict[str, int] = {}  # act → listens so far (trait patients)
        self.errors = errors or ErrorModel()
        self.answers = dict(answers or {})
        self.horizon = max(1, horizon)
        self.behaviors = KNOWN_BEHAVIORS | (behaviors or frozenset())
        self._rng = random.Random(seed)
        self._clock = 0.0
        self._commands = 0
        self._present = True
        self._lose_at: int | None = None
        self._ability = 0.5
        self._tug_pace = 1.0
        self._go_time: float | None = None
        self.session: SessionInfo | None = None
        # When events fall inside an act, and how long holds last: a stream of its own,
        # so the patient's answers are drawn as without events.
        self._timing = random.Random(seed * 7919 + 17)
        self._last: tuple[int, float] | None = None  # (command id, instant of its event)
        self._returned = False

    # ------------------------------------------------------------ protocol

    def connect(self, session: SessionInfo) -> None:
        """Start a new patient: draws ability, pace and when (if ever) they leave."""
        self.session = session
        rng = self._rng
        self._clock = 0.0
        self._commands = 0
        self._present = True
        self._ability = rng.random()
        self._tug_pace = rng.uniform(0.7, 1.8)
        self._go_time = None
        self._adapted = {}
        self._shown = set()
        self._listens = {}
        self._lose_at = (
            rng.randint(1, self.horizon) if rng.random() < self.errors.person_lost else None
        )

    def now(self) -> float:
        return self._clock

    def close(self) -> None:
        """Nothing to release."""

    def perform(self, command: Command) -> Sequence[Percept]:
        """Carry ``command`` out in virtual time; events first, terminal percept last.

        An event happens at an instant inside the command (drawn uniformly over its
        duration): ``cancel`` right after rewinds the clock to it."""
        # the robot setting its voice and listen for an adapted act is no moment of the
        # interaction: the patient neither leaves during it nor counts it (so the patient of
        # an adapted session leaves at the same question as the same one without adaptation)
        configuring = isinstance(command, RunBehavior) and command.name == ADAPT_BEHAVIOR
        self._commands += 0 if configuring else 1
        events: list[Percept] = []
        if (
            not configuring
            and self._lose_at is not None
            and self._commands >= self._lose_at
            and self._present
        ):
            self._lose_at = None
            self._present = False
            events.append(PersonLost())
        if self.errors.event_hazard > 0 and self._rng.random() < self.errors.event_hazard:
            events.append(self._random_event())
        terminal: Percept | None = None
        if self.traits is not None:
            traits = self.traits
            if (
                traits.wander
                and not configuring
                and self._present
                and self._trait_rng.random() < traits.wander
            ):
                self._present = False
                events.append(PersonLost())
            if isinstance(command, ShowOptions):
                self._shown.add(command.act_id)
            if isinstance(command, Say) and command.act_id in self._adapted:
                # slower speech takes longer: the spoken part scaled by 1 / rate
                rate = float(self._adapted[command.act_id].get("rate", "1") or 1)
                self._advance(0.35 * len(command.text.split()) * (1 / rate - 1))
        started = self._clock
        self._returned = False
        if self.traits is not None and isinstance(command, Listen):
            terminal = self._trait_listen(command)
        if terminal is None:
            terminal = self._terminal(command)
        if self._returned:
            events.append(PersonDetected())
        self._last = None
        if events:
            instant = started + self._timing.random() * (self._clock - started)
            self._last = (command.id, instant)
        return [*events, terminal]

    def cancel(self, command_id: int) -> Sequence[Percept]:
        """The executor cancelled ``command_id`` when its event came: the robot stopped
        ``CANCEL_LATENCY_S`` after that instant; the command ends cancelled."""
        if self._last is not None and self._last[0] == command_id:
            self._clock = self._last[1] + CANCEL_LATENCY_S
        self._last = None
        return [Failed(command_id=command_id, reason=CANCELLED)]

    def wait(self, until: frozenset[str], timeout_s: float) -> Sequence[Percept]:
        """Hold (the robot idle): the patient comes back, the battery charges, the
        clinician resumes — after a while drawn in virtual time, within ``timeout_s``."""
        timing = self._timing
        if "person_detected" in until:
            if self._present:
                self._advance(0.5)
                return [PersonDetected()]
            delay = timing.uniform(5.0, 25.0)
            if delay <= timeout_s and timing.random() < self.errors.patient_returns:
                self._advance(delay)
                self._present = True
                return [PersonDetected()]
            self._advance(timeout_s)
            return []
        if "battery_ok" in until:
            delay = timing.uniform(60.0, 300.0)
            if delay <= timeout_s:
                self._advance(delay)
                return [BatteryOk(level=0.8)]
        elif "resume" in until:
            delay = timing.uniform(5.0, 60.0)
            if delay <= timeout_s:
                self._advance(delay)
                return [Resumed()]
        self._advance(timeout_s)
        return []

    # ------------------------------------------------------------ internals

    def _advance(self, seconds: float) -> None:
        self._clock += max(0.0, seconds)

    def _random_event(self) -> Percept:
        names = [name for name, _ in INJECTABLE_EVENTS]
        weights = [weight for _, weight in INJECTABLE_EVENTS]
        kind = self._rng.choices(names, weights)[0]
        if kind == "person_lost":
            self._present = False
            return PersonLost()
        if kind == "person_detected":
            self._present = True
            return PersonDetected()
        if kind == "battery_low":
            return BatteryLow(level=round(self._rng.uniform(0.02, 0.15), 3))
        if kind == "stop":
            return StopPressed()
        if kind == "doctor_requested":
            return DoctorRequested()
        if kind == "response_change":
            return ResponseChangeRequested()
        if kind == "robot_fault":
            return RobotFault(message="simulated transient fault", recoverable=True)
        return UnknownPercept(type_name="sim_noise", payload="injected")

    def _terminal(self, command: Command) -> Percept:
        if isinstance(command, Say):
            self._advance(0.5 + 0.35 * len(command.text.split()))
            return Done(command_id=command.id)
        if isinstance(command, ShowOptions | ClearScreen):
            self._advance(0.1)
            return Done(command_id=command.id)
        if isinstance(command, CallSupervisor):
            self._advance(1.0)
            return Done(command_id=command.id)
        if isinstance(command, RunBehavior):
            return self._behavior(command)
        if isinstance(command, Listen):
            return self._listen(command)
        return Failed(command_id=command.id, reason=f"sim: unsupported command {command.kind}")

    def _behavior(self, command: RunBehavior) -> Percept:
        if command.name not in self.behaviors:
            self._advance(0.1)
            return Failed(command_id=command.id, reason=f"unknown behaviour {command.name!r}")
        if command.name == ADAPT_BEHAVIOR:
            self._advance(0.1)
            args = dict(command.args)
            if "act" in args:
                self._adapted[args["act"]] = args
            return Done(command_id=command.id)
        if command.name == "call_patient":
            wait = self._rng.uniform(5.0, 25.0)
            if self.traits is not None and self.traits.wander and not self._present:
                # a wanderer called back at once has not gone far; otherwise they have
                soon = dict(command.args).get("soon") == "true"
                wait = self._trait_rng.uniform(2.0, 6.0) if soon else wait + 15.0
            self._advance(wait)
            if self._present or self._rng.random() < self.errors.patient_returns:
                self._returned = not self._present
                self._present = True
                return Done(command_id=command.id)
            return Failed(command_id=command.id, reason="patient did not come back")
        self._advance(2.0 if command.name != "ignore" else 0.0)
        return Done(command_id=command.id)

    def _listen(self, command: Listen) -> Percept:
        rng = self._rng
        errors = self.errors
        if not self._present:
            self._advance(command.timeout_s)
            return NoAnswer(command_id=command.id, reason="nobody there")
        if command.expect is Expect.STAGE:
            return self._stage(command)
        if command.expect is Expect.POSE:
            return self._pose(command)
        if rng.random() < errors.rate("no_answer", command.act_id, command.answer_type):
            self._advance(command.timeout_s)
            return NoAnswer(command_id=command.id)
        self._advance(rng.uniform(0.8, 4.0))
        if command.expect is Expect.CONFIRMATION:
            value = "no" if rng.random() < errors.confirm_no else "yes"
            return AnswerGiven(value=value, raw=value, command_id=command.id)
        value = self._choose_answer(command)
        return AnswerGiven(value=value, raw=value, command_id=command.id)

    def _trait_listen(self, command: Listen) -> Percept | None:
        """The traits' effect on a listen for an answer (None: not a listen they touch).

        Common random numbers: the n-th listen to an act draws the same numbers whatever
        came before, so two sessions of one patient on one seed, with and without
        adaptation, differ only where the adaptation changed something."""
        traits = self.traits
        if traits is None or not self._present or command.expect is not Expect.ANSWER:
            return None
        count = self._listens.get(command.act_id, 0) + 1
        self._listens[command.act_id] = count
        draws = random.Random(f"traits:{self.seed}:{command.act_id}:{count}")
        u_tablet, u_hear, u_tap = draws.random(), draws.random(), draws.random()
        latency, tap_s, ask_s = (
            draws.uniform(6.0, 24.0),
            draws.uniform(2.0, 5.0),
            draws.uniform(2.0, 4.0),
        )
        settings = self._adapted.get(command.act_id, {})
        touch_first = settings.get("channel") == "touch" and bool(command.options)
        if touch_first and u_tablet < traits.tablet_averse:
            self._advance(command.timeout_s)
            return NoAnswer(command_id=command.id, reason="tablet not used")
        stream, self._rng = self._rng, random.Random(f"{self.seed}:{command.act_id}:{count}")
        try:
            if traits.hearing and not touch_first:
                louder = (
                    float(settings.get("volume", "1") or 1) > 1
                    or float(settings.get("rate", "1") or 1) < 1
                )
                if u_hear < traits.hearing * (0.35 if louder else 1.0):
                    if command.options and command.act_id in self._shown and u_tap < 0.4:
                        value = self._choose_answer(command)  # read the screen and tapped
                        self._advance(tap_s)
                        return AnswerGiven(value=value, raw=value, channel="touch",
                                           command_id=command.id)  # fmt: skip
                    if u_tap > 0.7:  # half of the rest stay silent until the listen ends
                        self._advance(command.timeout_s)
                        return NoAnswer(command_id=command.id, reason="timeout")
                    self._advance(ask_s)  # "pardon?"
                    return NoAnswer(command_id=command.id, reason="not understood")
            if traits.slow:
                if latency > command.timeout_s:
                    self._advance(command.timeout_s)
                    return NoAnswer(command_id=command.id, reason="timeout")
                # the latency is the whole response time, and a listen never outlasts its
                # timeout: the patient's draws are those of ``_listen``, its clock is not
                started = self._clock
                terminal = self._listen(command)
                spent = latency if isinstance(terminal, AnswerGiven) else command.timeout_s
                self._clock = started + spent
            else:
                terminal = self._listen(command)
        finally:
            self._rng = stream
        if isinstance(terminal, AnswerGiven):
            channel = "touch" if touch_first else "speech"
            return dataclasses.replace(terminal, channel=channel)
        return terminal

    def _choose_answer(self, command: Listen) -> str:
        """An implausible answer, a wrong one or a right one from the act's ``AnswerSpace``
        (in the session's language); closed items without a right answer: an option, drawn
        with the patient's ability."""
        rng = self._rng
        space = self.answers.get(command.act_id)
        act, kind = command.act_id, command.answer_type
        implausible = self.errors.rate("implausible", act, kind)
        wrong = self.errors.rate("wrong_answer", act, kind)
        if space is not None:
            draw = rng.random()
            if draw < implausible and space.implausible:
                return rng.choice(space.implausible)
            if not space.correct and command.options:
                return self._by_ability(command.options)
            if draw < implausible + wrong and space.plausible:
                return rng.choice(space.plausible)
            if space.correct:
                return rng.choice(space.correct)
            if space.plausible:
                return rng.choice(space.plausible)
        if command.options:
            return self._by_ability(command.options)
        return "I am not sure"

    def _by_ability(self, options: Sequence[Option]) -> str:
        """Option index ~ Binomial(n-1, ability): a consistent patient, varied scores."""
        count = len(options)
        index = sum(self._rng.random() < self._ability for _ in range(count - 1))
        return options[index].value

    def _stage(self, command: Listen) -> Percept:
        rng = self._rng
        stage = command.target
        if rng.random() < self._miss_probability(stage, command.act_id):
            self._advance(command.timeout_s)
            return NoAnswer(command_id=command.id, reason=f"{stage} not detected")
        if self._go_time is None and stage not in {"near_chair", "seated"}:
            self._go_time = self._clock
        self._advance(rng.uniform(1.0, 3.0) * self._tug_pace)
        elapsed = 0.0 if self._go_time is None else self._clock - self._go_time
        distance: float | None = None
        if any(word in stage for word in OVERSHOOT_STAGE_WORDS):
            distance = REQUIRED_DISTANCE_M
            if rng.random() < self.errors.rate("overshoot", command.act_id, command.answer_type):
                distance = round(REQUIRED_DISTANCE_M + rng.uniform(0.5, 2.0), 2)
        return StageDetected(
            stage=stage, elapsed_s=round(elapsed, 3), distance_m=distance, command_id=command.id
        )

    def _miss_probability(self, stage: str, act_id: str = "") -> float:
        """``stage_miss`` for a stage: the act's own rate, else the stage's own key, else the
        first key its name contains (``seated`` covers ``seated_again``), else 0."""
        own = self.errors.by_act.get(act_id, {})
        if "stage_miss" in own:
            return float(own["stage_miss"])
        misses = self.errors.stage_miss
        if stage in misses:
            return misses[stage]
        return next((p for key, p in misses.items() if key in stage), 0.0)

    def _pose(self, command: Listen) -> Percept:
        rng = self._rng
        self._advance(rng.uniform(2.0, 5.0))
        if rng.random() < self.errors.rate("wrong_pose", command.act_id, command.answer_type):
            arms = rng.choice((("left",), ("right",), ("left", "right")))
            return PoseObserved(
                pose=command.target, correct=False, wrong_arms=arms, command_id=command.id
            )
        hold = round(rng.uniform(3.0, 6.0), 2)
        return PoseObserved(pose=command.target, correct=True, hold_s=hold, command_id=command.id)
