"""Adapted sessions: a task prepared with a patient's adaptation, and simulated patients
with hidden traits.

``prepare_adapted`` compiles the task with the adaptation in the problem (``compile_task``'s
``adaptation``) and grounds and plans it like ``execution.session.prepare``; an empty
adaptation returns the unadapted preparation itself, so a session with adaptation off is
today's. ``run_patient`` is ``run_simulated`` with a patient who has traits.
"""

from __future__ import annotations

import time
from typing import Any

from hriplan.adaptation.policy import decide
from hriplan.adaptation.profiles import PatientProfile
from hriplan.adaptation.settings import Adaptation
from hriplan.execution.journal import JournalSink
from hriplan.execution.session import (
    PreparedTask,
    SessionOutcome,
    prepare_compiled,
    run_simulated,
)
from hriplan.model.compiler import compile_task
from hriplan.planner.api import Planner
from hriplan.robots.sim import ErrorModel, PatientTraits


def prepare_adapted(
    base: PreparedTask,
    adaptation: Adaptation | None,
    planner: Planner | None = None,
    *,
    planner_timeout_s: float = 5.0,
) -> PreparedTask:
    """``base`` (a ``prepare``d task) with ``adaptation`` expressed in its model."""
    if adaptation is None or adaptation.is_empty:
        return base
    started = time.perf_counter()
    return prepare_compiled(
        compile_task(base.compiled.task, base.lang, adaptation=adaptation),
        name=base.name,
        lang=base.lang,
        planner=planner,
        today=base.today,
        place=base.place,
        now=base.now,
        clock=base.now,
        planner_timeout_s=planner_timeout_s,
        started=started,
    )


def run_patient(
    prepared: PreparedTask,
    *,
    seed: int,
    traits: PatientTraits | None = None,
    errors: ErrorModel | None = None,
    journal: JournalSink | None = None,
    planner: Planner | None = None,
    adaptation: Adaptation | None = None,
) -> SessionOutcome:
    """One simulated session of a patient with ``traits`` (``run_simulated`` plus traits),
    whose journal carries the virtual clock (a profile learns latencies from it, for a
    patient without traits too; the session itself is ``run_simulated``'s); ``adaptation``
    is only written to the journal header (``prepared`` already has it)."""
    extra: dict[str, Any] = {}
    if adaptation is not None and not adaptation.is_empty:
        extra["adaptation"] = {**adaptation.to_dict(), "summary": adaptation.summary()}
    return run_simulated(
        prepared,
        seed=seed,
        planner=planner,
        errors=errors,
        journal=journal,
        traits=traits,
        header_extra=extra,
        robot_clock=True,
    )


def button_acts(prepared: PreparedTask) -> set[str]:
    """The acts (PDDL names) whose answers the tablet shows as buttons."""
    return {name for name, act in prepared.script.acts.items() if act.options}


def adaptation_for(profile: PatientProfile | None, prepared: PreparedTask) -> Adaptation:
    """What the next session of ``prepared`` (unadapted) adapts for the patient of
    ``profile`` (``policy.decide`` with the task's button acts); empty without a profile."""
    return decide(profile, prepared.compiled, button_acts(prepared))
