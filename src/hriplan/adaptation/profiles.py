"""Patient profiles learned from session journals, with their uncertainty.

A profile counts, per answer kind and per component, what happened each time the robot
listened for an answer: no answer (split by reason: not understood, timed out), an
implausible answer, how many attempts a usable answer took, and how long it took; per
channel (voice, touch) how often a listen on it gave a usable answer; per listen how often
the patient walked away. Rates are Beta posteriors over a weak prior (``PRIOR``), so one bad
day moves a profile only a little; everything is JSON (stored per patient), and ``reset``
gives the clinician a clean profile.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from hriplan.adaptation.settings import AdaptationError

PROFILE_VERSION = 1

#: Weak prior of every rate: Beta(1, 3), mean 0.25, worth four listens.
PRIOR = (1.0, 3.0)

#: The profile channel of listens offered on the tablet first (``channel`` counts a tap after
#: a question not heard as touch too; this one tells whether offering the tablet works).
TOUCH_FIRST = "touch_first"

#: Journal answer channels → profile channels (the simulator's default robot listens by voice).
CHANNEL_OF = {"speech": "voice", "sim": "voice", "voice": "voice", "touch": "touch"}


@dataclass(frozen=True, slots=True)
class Rate:
    """A Beta(alpha, beta) posterior of a probability: prior + successes / failures."""

    hits: float = 0.0
    misses: float = 0.0

    @property
    def alpha(self) -> float:
        return PRIOR[0] + self.hits

    @property
    def beta(self) -> float:
        return PRIOR[1] + self.misses

    @property
    def n(self) -> float:
        return self.hits + self.misses

    @property
    def mean(self) -> float:
        return self.alpha / (self.alpha + self.beta)

    def prob_above(self, threshold: float) -> float:
        """P(rate > threshold) under the posterior (regularised incomplete beta)."""
        return 1.0 - _beta_cdf(threshold, self.alpha, self.beta)

    def interval(self, mass: float = 0.9) -> tuple[float, float]:
        """The equal-tailed credible interval holding ``mass`` of the posterior."""
        tail = (1.0 - mass) / 2
        return (_beta_ppf(tail, self.alpha, self.beta), _beta_ppf(1 - tail, self.alpha, self.beta))

    def add(self, hit: bool) -> Rate:
        return Rate(self.hits + 1, self.misses) if hit else Rate(self.hits, self.misses + 1)

    def to_dict(self) -> dict[str, Any]:
        low, high = self.interval()
        return {"hits": self.hits, "misses": self.misses, "mean": round(self.mean, 4),
                "ci90": [round(low, 4), round(high, 4)]}  # fmt: skip


@dataclass(frozen=True, slots=True)
class Mean:
    """A running mean with its standard error (attempts needed, latency in seconds), and
    the largest value seen (``high``: a listen is never made shorter than that)."""

    n: int = 0
    total: float = 0.0
    squares: float = 0.0
    high: float | None = None

    @property
    def mean(self) -> float | None:
        return self.total / self.n if self.n else None

    @property
    def stderr(self) -> float | None:
        if self.n < 2:
            return None
        mean = self.total / self.n
        var = max(0.0, (self.squares - self.n * mean * mean) / (self.n - 1))
        return math.sqrt(var / self.n)

    def add(self, value: float) -> Mean:
        high = value if self.high is None else max(self.high, value)
        return Mean(self.n + 1, self.total + value, self.squares + value * value, high)

    def merge(self, other: Mean) -> Mean:
        """The values of both (pooling answer kinds)."""
        highs = [h for h in (self.high, other.high) if h is not None]
        return Mean(self.n + other.n, self.total + other.total, self.squares + other.squares,
                    max(highs) if highs else None)  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "total": self.total, "squares": self.squares,
                "mean": self.mean, "stderr": self.stderr, "max": self.high}  # fmt: skip


@dataclass(frozen=True, slots=True)
class Behaviour:
    """What one answer kind, or one component, does with this patient."""

    listens: int = 0
    no_answer: Rate = field(default_factory=Rate)
    not_understood: Rate = field(default_factory=Rate)
    timeout: Rate = field(default_factory=Rate)
    implausible: Rate = field(default_factory=Rate)
    attempts: Mean = field(default_factory=Mean)
    latency_s: Mean = field(default_factory=Mean)

    def to_dict(self) -> dict[str, Any]:
        return {
            "listens": self.listens,
            "no_answer": self.no_answer.to_dict(),
            "not_understood": self.not_understood.to_dict(),
            "timeout": self.timeout.to_dict(),
            "implausible": self.implausible.to_dict(),
            "attempts": self.attempts.to_dict(),
            "latency_s": self.latency_s.to_dict(),
        }


@dataclass(frozen=True, slots=True)
class Listen:
    """One listen for an answer, as a journal tells it."""

    kind: str
    component: str
    channel: str  # voice | touch: the one answered on, else the one offered first
    answered: bool
    plausible: bool
    reason: str = ""
    attempt: int = 1
    latency_s: float | None = None
    walked_away: bool = False
    offered: str = "voice"  # the channel offered first (touch: the buttons before the question)


@dataclass(frozen=True, slots=True)
class PatientProfile:
    """Everything learned about one patient's interaction (never about their scores)."""

    patient: str
    sessions: int = 0
    kinds: Mapping[str, Behaviour] = field(default_factory=dict)
    components: Mapping[str, Behaviour] = field(default_factory=dict)
    channels: Mapping[str, Rate] = field(default_factory=dict)
    walk_away: Rate = field(default_factory=Rate)
    overall: Behaviour = field(default_factory=Behaviour)  # every listen, pooled

    def kind(self, kind: str) -> Behaviour:
        return self.kinds.get(kind, Behaviour())

    def channel(self, channel: str) -> Rate:
        return self.channels.get(channel, Rate())

    def learn(self, listens: Iterable[Listen]) -> PatientProfile:
        """The profile after one more session's listens."""
        kinds = dict(self.kinds)
        components = dict(self.components)
        channels = dict(self.channels)
        walk = self.walk_away
        overall = self.overall
        for listen in listens:
            overall = _learn(overall, listen)
            kinds[listen.kind] = _learn(kinds.get(listen.kind, Behaviour()), listen)
            components[listen.component] = _learn(
                components.get(listen.component, Behaviour()), listen
            )
            channel = channels.get(listen.channel, Rate())
            channels[listen.channel] = channel.add(listen.answered and listen.plausible)
            if listen.offered == "touch":  # the tablet first: did it work (not a tap after)?
                first = channels.get(TOUCH_FIRST, Rate())
                channels[TOUCH_FIRST] = first.add(listen.answered and listen.plausible)
            walk = walk.add(listen.walked_away)
        return replace(self, sessions=self.sessions + 1, kinds=kinds, components=components,
                       channels=channels, walk_away=walk, overall=overall)  # fmt: skip

    def reset(self) -> PatientProfile:
        """A clean profile (the clinician's reset): only the patient stays."""
        return PatientProfile(self.patient)

    def to_dict(self) -> dict[str, Any]:
        return {
            "version": PROFILE_VERSION,
            "patient": self.patient,
            "sessions": self.sessions,
            "prior": list(PRIOR),
            "kinds": {k: b.to_dict() for k, b in sorted(self.kinds.items())},
            "components": {k: b.to_dict() for k, b in sorted(self.components.items())},
            "channels": {k: r.to_dict() for k, r in sorted(self.channels.items())},
            "walk_away": self.walk_away.to_dict(),
            "overall": self.overall.to_dict(),
        }

    @staticmethod
    def from_dict(data: Mapping[str, Any], source: str = "profile") -> PatientProfile:
        try:
            if data.get("version") != PROFILE_VERSION:
                raise ValueError(f"version {data.get('version')!r}, expected {PROFILE_VERSION}")
            return PatientProfile(
                patient=str(data["patient"]),
                sessions=int(data["sessions"]),
                kinds={k: _behaviour(v) for k, v in data["kinds"].items()},
                components={k: _behaviour(v) for k, v in data["components"].items()},
                channels={k: _rate(v) for k, v in data["channels"].items()},
                walk_away=_rate(data["walk_away"]),
                overall=_behaviour(data["overall"]),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            raise AdaptationError(
                f"{source}: not a patient profile ({type(error).__name__}: {error})",
                hint="write it with PatientProfile.save, or reset the patient's profile",
            ) from None

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")

    @staticmethod
    def load(path: str | Path) -> PatientProfile:
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as error:
            raise AdaptationError(
                f"{path}: cannot read the profile ({error})", hint="check the file"
            ) from None
        if not isinstance(data, dict):
            raise AdaptationError(f"{path}: not a patient profile", hint="check the file")
        return PatientProfile.from_dict(data, str(path))


def _learn(behaviour: Behaviour, listen: Listen) -> Behaviour:
    usable = listen.answered and listen.plausible
    return Behaviour(
        listens=behaviour.listens + 1,
        no_answer=behaviour.no_answer.add(not listen.answered),
        not_understood=behaviour.not_understood.add(
            not listen.answered and listen.reason == "not understood"
        ),
        timeout=behaviour.timeout.add(not listen.answered and listen.reason == "timeout"),
        implausible=behaviour.implausible.add(listen.answered and not listen.plausible),
        attempts=behaviour.attempts.add(listen.attempt) if usable else behaviour.attempts,
        latency_s=(
            behaviour.latency_s.add(listen.latency_s)
            if listen.latency_s is not None and listen.answered
            else behaviour.latency_s
        ),
    )


def _rate(data: Mapping[str, Any]) -> Rate:
    return Rate(float(data["hits"]), float(data["misses"]))


def _mean(data: Mapping[str, Any]) -> Mean:
    high = data.get("max")  # absent from profiles written before it was kept: unknown
    return Mean(int(data["n"]), float(data["total"]), float(data["squares"]),
                None if high is None else float(high))  # fmt: skip


def _behaviour(data: Mapping[str, Any]) -> Behaviour:
    return Behaviour(
        listens=int(data["listens"]),
        no_answer=_rate(data["no_answer"]),
        not_understood=_rate(data["not_understood"]),
        timeout=_rate(data["timeout"]),
        implausible=_rate(data["implausible"]),
        attempts=_mean(data["attempts"]),
        latency_s=_mean(data["latency_s"]),
    )


# ------------------------------------------------------------------ from a journal


def listens_of_journal(
    records: Iterable[Mapping[str, Any]], kind_of_act: Mapping[str, str]
) -> list[Listen]:
    """The listens for an answer of one session's journal records.

    ``kind_of_act`` maps act (PDDL name) → answer kind (the compiled task's). A listen is an
    ``answer`` record of an act; the channel is the one answered on, else the one the
    act's ``adapt`` behaviour offered first (voice when none); latency is the time from the
    listen's ``action`` record to its ``percepts``: wall time (``at``) in a real session, the
    virtual clock (``robot_at``) in a simulated one, which only trait patients' journals
    carry; a ``person_lost`` percept walks away from the act being listened to.
    """
    out: list[Listen] = []
    offered: dict[str, str] = {}
    listen_at: dict[int, tuple[str, float | None]] = {}  # action index → (act, at)
    latency: dict[str, float] = {}
    lost: set[str] = set()
    current = ""
    virtual = False
    for record in records:
        kind = record.get("type")
        if kind == "session":
            virtual = record.get("robot") == "sim"
        elif kind == "action":
            step = str(record.get("step", ""))
            parts = step.strip("()").split()
            if len(parts) >= 3 and parts[0].startswith("communicate"):
                current = parts[2]
                for command in record.get("commands") or ():
                    if command.get("type") == "run_behavior" and command.get("name") == "adapt":
                        args = dict(command.get("args") or ())
                        offered[current] = "touch" if args.get("channel") == "touch" else "voice"
            if len(parts) >= 3 and parts[0] == "receive-response":
                listen_at[int(record.get("index", -1))] = (parts[2], _clock(record, virtual))
        elif kind == "percepts":
            items = record.get("items") or ()
            if any(item.get("type") == "person_lost" for item in items) and current:
                lost.add(current)
            entry = listen_at.pop(int(record.get("action_index", -2)), None)
            at = _clock(record, virtual)
            if entry is not None and entry[1] is not None and at is not None:
                latency[entry[0]] = max(0.0, at - entry[1])
        elif kind == "answer":
            act = str(record.get("act", ""))
            if act not in kind_of_act:
                continue
            answered = record.get("value") is not None
            channel = CHANNEL_OF.get(str(record.get("channel") or ""), "")
            out.append(
                Listen(
                    kind=kind_of_act[act],
                    component=str(record.get("component", "")),
                    channel=channel or offered.get(act, "voice"),
                    answered=answered,
                    plausible=bool(record.get("plausible")),
                    reason=str(record.get("no_answer", "")) if not answered else "",
                    attempt=int(record.get("attempt") or 1),
                    latency_s=latency.pop(act, None),
                    walked_away=act in lost,
                    offered=offered.get(act, "voice"),
                )
            )
            lost.discard(act)
    return out


def _clock(record: Mapping[str, Any], virtual: bool) -> float | None:
    """When ``record`` happened on the session's clock (none: that clock is not there)."""
    value = record.get("robot_at" if virtual else "at")
    return float(value) if isinstance(value, int | float) else None


def kinds_of(compiled: Any) -> dict[str, str]:
    """act (PDDL name) → answer kind, for every act of a compiled task that takes an answer."""
    return {
        act.name: act.answer.type
        for act in compiled.interaction.all_acts()
        if act.answer is not None and act.requires_response
    }


# ------------------------------------------------------------------ the Beta distribution


def _beta_cdf(x: float, a: float, b: float) -> float:
    """Regularised incomplete beta I_x(a, b) (continued fraction, Numerical Recipes §6.4)."""
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    ln_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(ln_front + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1) / (a + b + 2):
        return front * _beta_fraction(x, a, b) / a
    return 1.0 - front * _beta_fraction(1 - x, b, a) / b


def _beta_fraction(x: float, a: float, b: float) -> float:
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-12:
            break
    return h


def _beta_ppf(q: float, a: float, b: float) -> float:
    """The q-quantile of Beta(a, b), by bisection on the cdf."""
    low, high = 0.0, 1.0
    for _ in range(60):
        mid = (low + high) / 2
        if _beta_cdf(mid, a, b) < q:
            low = mid
        else:
            high = mid
    return (low + high) / 2
