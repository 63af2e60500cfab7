"""The standard events and behaviours every task has unless it overrides them."""

from __future__ import annotations

from typing import Final

from hriplan.model.taskfile import BehaviorSpec, EventSpec

RESPONSE_FAILED: Final = "response_failed"
COMPONENT_FAILED: Final = "component_failure"
MAX_FAILED_COMPONENTS: Final = "too_many_failed"
SKIP_REQUESTED: Final = "skip_requested"

STANDARD_EVENTS: Final[dict[str, EventSpec]] = {
    "patient_absent": EventSpec(
        behavior="call_patient",
        kind="interrupt",
        description="The robot no longer detects the person.",
    ),
    "doctor_needed": EventSpec(
        behavior="call_doctor",
        kind="interrupt",
        description="The person asks for help or the clinician.",
    ),
    "low_battery": EventSpec(
        behavior="pause_for_charging", kind="interrupt", description="Battery very low."
    ),
    "stop_pressed": EventSpec(
        behavior="wait_resume", kind="interrupt", description="The pause button was pressed."
    ),
    SKIP_REQUESTED: EventSpec(
        behavior="ignore", kind="skip", description="The person asks to skip this item."
    ),
}
"""Exogenous events (sensed). ``kind: skip`` events are handled by skipping the component."""

FLOW_EVENTS: Final[dict[str, tuple[str, str]]] = {
    RESPONSE_FAILED: ("ignore", "An act was repeated its maximum without a usable answer."),
    COMPONENT_FAILED: ("ignore", "A component failed (too many failed responses)."),
    MAX_FAILED_COMPONENTS: ("call_doctor", "Too many components failed."),
}
"""Events the domain raises itself; their default behaviours can be overridden per task."""

STANDARD_BEHAVIORS: Final[dict[str, BehaviorSpec]] = {
    "ignore": BehaviorSpec(description="Do nothing special.", command="none"),
    "call_patient": BehaviorSpec(
        description="Look for the person and ask them to come back.",
        command="call_patient",
        say={
            "en": ["Please come back in front of me, so that we can go on."],
            "es": ["Por favor, vuelva delante de mí para que podamos continuar."],
        },
    ),
    "call_doctor": BehaviorSpec(
        description="Call the clinician and wait for them.",
        command="call_supervisor",
        say={
            "en": ["I am calling the clinician. Please wait a moment."],
            "es": ["Voy a llamar al profesional sanitario. Espere un momento, por favor."],
        },
    ),
    "wait_resume": BehaviorSpec(
        description="Pause until the resume button is pressed.",
        command="pause",
        say={"en": ["We will take a short pause."], "es": ["Vamos a hacer una pequeña pausa."]},
    ),
    "pause_for_charging": BehaviorSpec(
        description="Pause and ask for the robot to be charged.",
        command="request_charge",
        say={
            "en": ["My battery is low. Please wait while I am charged."],
            "es": ["Me queda poca batería. Espere mientras me cargan, por favor."],
        },
    ),
}
