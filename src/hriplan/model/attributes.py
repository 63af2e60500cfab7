"""The conceptual model's attributes (paper, Tables 1-3) and what each percept sets.

Every predicate and function of the general domain is one of three kinds:

* definition: the structure of the interaction, written once by the compiler;
* internal: control state changed only by the effects of actions;
* external: control state that the monitor overwrites from what the robot senses.

The execution monitor computes the next state as "effects applied to the old state, then the
external facts replaced by the percepts"; ``PERCEPT_FACTS`` says which external facts each kind
of percept sets, so no other module has to re-derive it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from types import MappingProxyType
from typing import Final


class AttributeKind(enum.Enum):
    DEFINITION = "definition"
    INTERNAL = "internal"
    EXTERNAL = "external"


@dataclass(frozen=True, slots=True)
class Attribute:
    """One attribute of the conceptual model and its PDDL symbol."""

    symbol: str
    concept: str
    kind: AttributeKind
    numeric: bool
    description: str
    in_paper: bool = True


_D, _I, _E = AttributeKind.DEFINITION, AttributeKind.INTERNAL, AttributeKind.EXTERNAL

ATTRIBUTES: Final[tuple[Attribute, ...]] = (
    # Table 1: definition
    Attribute("components", "interaction", _D, True, "number of (nominal) components"),
    Attribute("max_failed_components", "interaction", _D, True, "failed components allowed"),
    Attribute("component_position", "component", _D, True, "position in the interaction"),
    Attribute("responses_required", "component", _D, True, "responses needed to finish"),
    Attribute("max_failed_responses", "component", _D, True, "failed responses allowed"),
    Attribute("requires_confirmation", "component", _D, False, "the answer must be confirmed"),
    Attribute("has_alternative", "component", _D, False, "there is an alternative component"),
    Attribute("alternative", "component", _D, False, "relation: component -> its alternative"),
    Attribute("has_restoration_points", "component", _D, False, "its acts have restoration points"),
    Attribute("has_hints", "component", _D, False, "one or more of its acts has a hint"),
    Attribute("behavior_of_event", "component", _D, False, "component-event-behaviour relation"),
    Attribute("belongs", "com_act", _D, False, "the act belongs to the component"),
    Attribute("com_act_position", "com_act", _D, True, "position of the act in its component"),
    Attribute("max_repetitions", "com_act", _D, True, "times the act may be said"),
    Attribute(
        "component_step",
        "component",
        _D,
        True,
        "position increment to the next component",
        in_paper=False,
    ),
    Attribute("is_last_of_component", "com_act", _D, False, "last act of its component"),
    Attribute("is_1st_component_farewell", "com_act", _D, False, "first act of the farewell"),
    Attribute("is_restoration_point", "com_act", _D, False, "go back here after an event"),
    Attribute("requires_behavior", "com_act", _D, False, "a behaviour runs during the act"),
    Attribute(
        "behavior_of_act", "com_act", _D, False, "which behaviour runs during it", in_paper=False
    ),
    Attribute("requires_response", "com_act", _D, False, "directive act: a response is expected"),
    Attribute("requires_plausible_response", "com_act", _D, False, "response must be plausible"),
    Attribute("requires_correct_response", "com_act", _D, False, "response must be correct"),
    Attribute("hint", "com_act", _D, False, "relation: act -> its hint act"),
    Attribute("has_hint", "com_act", _D, False, "the act has a hint", in_paper=False),
    Attribute("response_failed_behavior", "com_act", _D, False, "act-event-behaviour relation"),
    # Table 2: internal
    Attribute("interaction_configured", "interaction", _I, False, "configured"),
    Attribute("interaction_finished", "interaction", _I, False, "finished"),
    Attribute("current_component", "interaction", _I, True, "position of the current component"),
    Attribute("current_com_act", "interaction", _I, True, "position of the current act"),
    Attribute("current_restoration_point", "interaction", _I, False, "current restoration point"),
    Attribute("failed_components", "interaction", _I, True, "number of failed components"),
    Attribute(
        "call_supervisor",
        "interaction",
        _I,
        False,
        "call the supervisor at the end",
        in_paper=False,
    ),
    Attribute("component_finished", "component", _I, False, "the component is finished"),
    Attribute("component_failed", "component", _I, False, "the component failed"),
    Attribute("number_failed_responses", "component", _I, True, "failed attempts at a response"),
    Attribute("responses_received", "component", _I, True, "responses accepted"),
    Attribute(
        "confirmation_pending",
        "component",
        _I,
        False,
        "its answer is yet to be confirmed",
        in_paper=False,
    ),
    Attribute("repetitions", "com_act", _I, True, "times the act was said"),
    # Table 3: external
    Attribute("can_continue", "interaction", _E, False, "nothing interrupts the interaction"),
    Attribute("waiting_for_response", "interaction", _E, False, "a response is due now"),
    Attribute("waiting_for_confirmation", "interaction", _E, False, "a confirmation is due now"),
    Attribute("response_change_required", "interaction", _E, False, "the answer must change"),
    Attribute("waiting_for_response_change", "interaction", _E, False, "changed answer is due"),
    Attribute("response_received", "component", _E, False, "a response was received"),
    Attribute("response_is_plausible", "component", _E, False, "the response is plausible"),
    Attribute("response_is_correct", "component", _E, False, "the response is correct"),
    Attribute("detected_event", "event", _E, False, "the event was detected"),
)

ATTRIBUTE_KIND: Final = MappingProxyType({a.symbol: a.kind for a in ATTRIBUTES})


def symbols_of(kind: AttributeKind, numeric: bool | None = None) -> frozenset[str]:
    """PDDL symbols of one kind (predicates only, functions only, or both)."""
    return frozenset(
        a.symbol for a in ATTRIBUTES if a.kind is kind and (numeric is None or a.numeric == numeric)
    )


EXTERNAL_PREDICATES: Final = symbols_of(AttributeKind.EXTERNAL, numeric=False)
EXTERNAL_FUNCTIONS: Final = symbols_of(AttributeKind.EXTERNAL, numeric=True)


class PerceptKind(enum.Enum):
    """What the converter can report after dispatching an action."""

    ANSWER = "answer"  # a response was heard/touched/detected and judged
    NO_ANSWER = "no_answer"  # the time for a response ran out
    CONFIRMED = "confirmed"
    NOT_CONFIRMED = "not_confirmed"  # includes no confirmation at all
    CHANGED_ANSWER = "changed_answer"
    EVENT = "event"  # person lost, help asked, battery low, stop pressed, skip asked
    DONE = "done"  # the action ran as expected; nothing else was sensed


@dataclass(frozen=True, slots=True)
class FactUpdate:
    """One external fact a percept sets; ``args`` name placeholders filled by the converter:
    ``component`` (the current component) and ``event`` (the detected event)."""

    symbol: str
    args: tuple[str, ...]
    value: bool | str
    """True/False, or ``"plausible"``/``"correct"``: taken from the answer's judgement."""


PERCEPT_FACTS: Final[MappingProxyType[PerceptKind, tuple[FactUpdate, ...]]] = MappingProxyType(
    {
        PerceptKind.ANSWER: (
            FactUpdate("waiting_for_response", (), False),
            FactUpdate("response_received", ("component",), True),
            FactUpdate("response_is_plausible", ("component",), "plausible"),
            FactUpdate("response_is_correct", ("component",), "correct"),
        ),
        PerceptKind.NO_ANSWER: (
            FactUpdate("waiting_for_response", (), False),
            FactUpdate("response_received", ("component",), False),
            FactUpdate("response_is_plausible", ("component",), False),
            FactUpdate("response_is_correct", ("component",), False),
        ),
        PerceptKind.CONFIRMED: (
            FactUpdate("waiting_for_confirmation", (), False),
            FactUpdate("response_change_required", (), False),
        ),
        PerceptKind.NOT_CONFIRMED: (
            FactUpdate("waiting_for_confirmation", (), False),
            FactUpdate("response_change_required", (), True),
        ),
        PerceptKind.CHANGED_ANSWER: (FactUpdate("waiting_for_response_change", (), False),),
        PerceptKind.EVENT: (
            FactUpdate("can_continue", (), False),
            FactUpdate("detected_event", ("event",), True),
            FactUpdate("waiting_for_response", (), False),
            FactUpdate("response_received", ("component",), False),
        ),
        PerceptKind.DONE: (),
    }
)
"""Which external facts each percept kind overwrites (everything else keeps the value the
action's effects gave it). A ``skip``-kind event (the recipient asks to skip) also sets
``can_continue`` false: skip-component restores it."""
