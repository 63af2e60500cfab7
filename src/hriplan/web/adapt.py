"""Patient profiles and adaptation in the web app.

* ``for_new_session``: whether and how a new session is adapted to its patient — the
  clinician's switch, the patient's stored profile and ``hriplan.adaptation``'s policy
  (``adaptation_for``); the live session then compiles the task with it
  (``prepare_adapted``), so the planner carries the adaptation, not the executor.
* ``learn_session``: when a session ends (however it ends), the listens of its journal
  (``listens_of_journal``) are added to the patient's profile in the store.
* ``profile_rows`` / ``next_adaptations``: the profile and what the next session would
  adapt, in the clinician's words, for the patient's page.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from hriplan.adaptation.profiles import (
    Behaviour,
    PatientProfile,
    Rate,
    kinds_of,
    listens_of_journal,
)
from hriplan.adaptation.settings import ActAdaptation, Adaptation
from hriplan.web import catalog, runner

if TYPE_CHECKING:
    from hriplan.web.live import SessionManager

log = logging.getLogger("hriplan.web.adapt")

#: Tasks whose next adaptation the patient's page shows (the newest ones they had).
TASKS_SHOWN = 3


@dataclass(frozen=True, slots=True)
class SessionAdaptation:
    """What one session is adapted to: the clinician's switch, the adaptation the task is
    compiled with (``None``: exactly today's session), and why not when it is not."""

    requested: bool
    adaptation: Adaptation | None
    profile_sessions: int
    note: str = ""
    lines: tuple[Mapping[str, Any], ...] = ()  # {"items", "change", "because"} for people

    @property
    def applied(self) -> bool:
        return self.adaptation is not None and not self.adaptation.is_empty

    def record(self) -> dict[str, Any]:
        """What the session's row keeps (the console's "Adapted: … because …")."""
        return {
            "requested": self.requested,
            "applied": self.applied,
            "profile_sessions": self.profile_sessions,
            "note": self.note,
            "lines": [dict(line) for line in self.lines],
            "summary": self.adaptation.summary() if self.applied and self.adaptation else [],
            "adaptation": self.adaptation.to_dict() if self.applied and self.adaptation else None,
        }

    def header(self) -> dict[str, Any]:
        """Fields of the journal's session record (as ``run_patient`` writes them)."""
        if not self.applied or self.adaptation is None:
            return {}
        return {"adaptation": {**self.adaptation.to_dict(), "summary": self.adaptation.summary()}}


def base_prepared(manager: SessionManager, task_name: str, task_yaml: str, lang: str) -> Any:
    """The task compiled, grounded and planned without adaptation (shared, cached)."""
    path = runner.task_file(manager.config, task_name, task_yaml)
    return runner._prepare_cached(manager.prepared_cache, path, lang)


def for_new_session(
    manager: SessionManager,
    *,
    patient_id: int,
    task_name: str,
    task_yaml: str,
    lang: str,
    requested: bool,
) -> SessionAdaptation:
    """The adaptation of a new session of ``task_name`` for the patient (blocking: it may
    prepare the task; call it from a thread)."""
    from hriplan.adaptation.session import adaptation_for

    profile = manager.store.patient_profile(patient_id)
    sessions = profile.sessions if profile is not None else 0
    if not requested:
        return SessionAdaptation(False, None, sessions, "adaptation switched off for this session")
    if profile is None or sessions == 0:
        return SessionAdaptation(True, None, 0, "no profile yet: the standard session")
    base = base_prepared(manager, task_name, task_yaml, lang)
    adaptation = adaptation_for(profile, base)
    if adaptation.is_empty:
        return SessionAdaptation(
            True,
            None,
            sessions,
            f"nothing to adapt: the profile ({sessions} session{'s' * (sessions != 1)}) "
            "shows no need",
        )
    return SessionAdaptation(
        True, adaptation, sessions, "", tuple(explain(adaptation, base, task_yaml, lang))
    )


def explain(
    adaptation: Adaptation, prepared: Any, task_yaml: str, lang: str
) -> list[dict[str, Any]]:
    """The adaptation in the clinician's words: items sharing a change and its reasons are
    one line, named by their titles."""
    labels = catalog.item_labels(task_yaml, lang)
    component_of = {
        act.name: component.id
        for component in prepared.compiled.interaction.components
        for act in component.acts
    }
    grouped: dict[tuple[str, str], list[str]] = {}
    for name, act in sorted(adaptation.acts.items()):
        if act.is_default:
            continue
        cid = component_of.get(name, name)
        title = labels[cid].title if cid in labels else cid
        items = grouped.setdefault((describe_change(act), "; ".join(act.reasons)), [])
        if title not in items:
            items.append(title)
    lines: list[dict[str, Any]] = [
        {"items": items, "change": change, "because": because}
        for (change, because), items in grouped.items()
    ]
    if adaptation.call_back_soon:
        lines.append(
            {
                "items": [],
                "change": "calls the patient back at once when they leave",
                "because": adaptation.call_back_reason,
            }
        )
    return lines


def describe_change(act: ActAdaptation) -> str:
    parts = []
    if act.channel == "touch":
        parts.append("the tablet's buttons first")
    if act.volume != 1.0:
        parts.append(f"louder voice (volume ×{act.volume:g})")
    if act.speech_rate != 1.0:
        parts.append(f"slower speech (rate ×{act.speech_rate:g})")
    if act.listen_timeout_s is not None:
        parts.append(f"waits up to {act.listen_timeout_s:g} s for an answer")
    return ", ".join(parts)


# ------------------------------------------------------------------ learning


def learn_session(manager: SessionManager, session_id: str) -> PatientProfile | None:
    """Add the session's journal records not learned yet to its patient's profile; the new
    profile, or ``None`` when there was nothing new (blocking)."""
    store = manager.store
    row = store.session_row(session_id)
    if row is None:
        return None
    after = row.profile_seq or 0
    if not any(e.seq > after for e in store.journal(session_id, kinds=["answer"])):
        return None  # no question was asked since: nothing to learn (and no task to prepare)
    kinds = kinds_of(base_prepared(manager, row.task_name, row.task_yaml, row.language).compiled)
    resumed = row.profile_seq is not None  # its first part is in the profile already

    def learn(profile: PatientProfile, records: Sequence[Mapping[str, Any]]) -> PatientProfile:
        listens = listens_of_journal(records, kinds)
        if not listens:  # ended before any question: nothing to learn
            return profile
        learned = profile.learn(listens)
        return replace(learned, sessions=profile.sessions) if resumed else learned

    return store.learn_session(session_id, learn)


def learn_quietly(manager: SessionManager, session_id: str) -> None:
    """``learn_session`` for a session that just ended: a failure is logged, never raised
    (the session's answers and result are stored already)."""
    try:
        learn_session(manager, session_id)
    except Exception:
        log.exception("session %s: its patient's profile did not learn from it", session_id)


# ------------------------------------------------------------------ the patient's page


def rate_text(rate: Rate, of: str = "") -> dict[str, Any]:
    """A rate as a clinician reads it: the estimate and the range it likely lies in."""
    low, high = rate.interval(0.9)
    return {
        "mean": f"{rate.mean:.0%}",
        "range": f"{low:.0%}–{high:.0%}",
        "n": int(rate.n),
        "of": of,
        "beta": f"Beta({rate.alpha:g}, {rate.beta:g})",
    }


def behaviour_row(name: str, behaviour: Behaviour) -> dict[str, Any]:
    attempts, latency = behaviour.attempts.mean, behaviour.latency_s.mean
    return {
        "name": name,
        "listens": behaviour.listens,
        "no_answer": rate_text(behaviour.no_answer),
        "not_understood": rate_text(behaviour.not_understood),
        "timeout": rate_text(behaviour.timeout),
        "implausible": rate_text(behaviour.implausible),
        "attempts": "—" if attempts is None else f"{attempts:.1f}",
        "latency": "—" if latency is None else f"{latency:.1f} s",
    }


CHANNEL_NAMES = {"touch": "Tablet buttons (touch)", "voice": "Voice"}


def profile_rows(profile: PatientProfile) -> dict[str, Any]:
    """The profile for the patient's page: per kind of question, per channel, walking away."""
    kinds = [behaviour_row(f"{kind} questions", b) for kind, b in sorted(profile.kinds.items())]
    if len(kinds) != 1:  # one kind only: its row is the pooled one
        kinds.insert(0, behaviour_row("all questions", profile.overall))
    return {
        "sessions": profile.sessions,
        "rows": kinds,
        "channels": [
            {"name": CHANNEL_NAMES.get(name, name), **rate_text(rate)}
            for name, rate in sorted(profile.channels.items())
        ],
        "walk_away": rate_text(profile.walk_away),
    }


def next_adaptations(
    manager: SessionManager, patient_id: int, tasks: Sequence[tuple[str, str, str]]
) -> list[dict[str, Any]]:
    """For each (task name, task text, language): what its next session would adapt and
    why (blocking: a task not prepared yet is prepared once)."""
    out = []
    for name, text, lang in tasks[:TASKS_SHOWN]:
        try:
            decided = for_new_session(
                manager,
                patient_id=patient_id,
                task_name=name,
                task_yaml=text,
                lang=lang,
                requested=True,
            )
        except Exception as error:  # a task that no longer plays must not break the page
            log.warning("adaptation of %s not shown: %s", name, error)
            continue
        out.append(
            {
                "task": name,
                "lang": lang,
                "applied": decided.applied,
                "note": decided.note,
                "lines": decided.lines,
            }
        )
    return out
