"""The conceptual interaction model (paper, Figure 3) as the compiler resolves it.

Interaction -> ordered Components -> ordered CommunicativeActs, plus Events and Behaviors.
Every name here is the PDDL object that stands for it, so a plan step maps straight back to
the component, the act, and the texts the robot says.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from hriplan.model.taskfile import AnswerSpec, ScoringSpec

ActKind = Literal["say", "ask", "do", "option", "hint"]
EventKind = Literal[
    "interrupt", "skip", "response_failed", "component_failed", "max_failed_components"
]


@dataclass(frozen=True, slots=True)
class Behavior:
    """Something the robot does (call the patient, show a video, point at an arm)."""

    name: str
    description: str = ""
    texts: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    command: str = ""
    args: Mapping[str, object] = field(default_factory=dict)

    def text(self, lang: str, repetition: int = 1) -> str:
        return pick_text(self.texts, lang, repetition)


@dataclass(frozen=True, slots=True)
class Event:
    """Something the robot can detect, with the kind of recovery it calls for."""

    name: str
    kind: EventKind
    default_behavior: str
    description: str = ""


@dataclass(frozen=True, slots=True)
class CommunicativeAct:
    """One uninterrupted act of the robot (a sentence, maybe with a behaviour).

    ``name`` is the PDDL object, ``id`` the act's id inside its component (``a1``, ``t1``),
    ``yaml_path`` where it came from in the task file.
    """

    name: str
    id: str
    component: str
    position: int
    kind: ActKind
    texts: Mapping[str, tuple[str, ...]]
    max_repetitions: int
    requires_response: bool = False
    requires_plausible: bool = False
    requires_correct: bool = False
    is_restoration_point: bool = False
    is_first: bool = False
    is_last: bool = False
    is_farewell: bool = False
    behavior: str | None = None
    hint: str | None = None
    on_fail: str | None = None
    answer: AnswerSpec | None = None
    hint_of: str | None = None
    yaml_path: str = ""

    @property
    def qualified_id(self) -> str:
        """``component.act``, unique in the task (what answers are keyed by)."""
        return f"{self.component}.{self.id}"

    def text(self, lang: str, repetition: int = 1) -> str:
        """What to say on the ``repetition``-th time (1-based): later phrasings, then the last."""
        return pick_text(self.texts, lang, repetition)


@dataclass(frozen=True, slots=True)
class Component:
    """An interaction component (introduction, one question, a pose, the farewell)."""

    name: str
    id: str
    position: float
    """Index in the interaction; an alternative sits at its original's + 0.5."""
    acts: tuple[CommunicativeAct, ...]
    responses_required: int
    max_failed_responses: int
    title: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    section: str = ""
    requires_confirmation: bool = False
    alternative: str | None = None
    alternative_for: str | None = None
    event_behaviors: Mapping[str, str] = field(default_factory=dict)
    yaml_path: str = ""

    @property
    def has_restoration_points(self) -> bool:
        return any(act.is_restoration_point for act in self.acts)

    @property
    def has_hints(self) -> bool:
        return any(act.hint is not None for act in self.acts)

    @property
    def directive_acts(self) -> tuple[CommunicativeAct, ...]:
        return tuple(act for act in self.acts if act.requires_response)

    def title_text(self, lang: str) -> str:
        return pick_text(self.title, lang, 1) if self.title else self.id


@dataclass(frozen=True, slots=True)
class Interaction:
    """The whole resolved task: what the compiler turns into a PDDL problem."""

    name: str
    title: Mapping[str, tuple[str, ...]]
    languages: tuple[str, ...]
    components: tuple[Component, ...]
    """Nominal components in order, then alternatives."""
    hint_acts: tuple[CommunicativeAct, ...]
    events: tuple[Event, ...]
    behaviors: tuple[Behavior, ...]
    max_failed_components: int
    scoring: ScoringSpec

    @property
    def nominal_components(self) -> tuple[Component, ...]:
        return tuple(c for c in self.components if c.alternative_for is None)

    def all_acts(self) -> tuple[CommunicativeAct, ...]:
        return tuple(act for c in self.components for act in c.acts) + self.hint_acts


def pick_text(texts: Mapping[str, tuple[str, ...]], lang: str, repetition: int) -> str:
    """The phrasing for a repetition in ``lang`` (falls back to English, then any language)."""
    phrasings = texts.get(lang) or texts.get("en") or next(iter(texts.values()), ())
    if not phrasings:
        return ""
    return phrasings[min(max(repetition, 1), len(phrasings)) - 1]
