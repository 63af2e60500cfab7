"""From a patient's profile to the next session's adaptation, within clinical limits.

Each rule fires only when the posterior is confident (``CONFIDENCE``) that the patient's
rate is well above what any patient shows, so a patient with no trait keeps today's
interaction exactly, and one bad session does not change it:

* questions not understood by voice → louder, slower speech; for items with buttons, the
  tablet first, unless touch has worked worse than voice for this patient; and, once the
  patient's answer latency is known, a listen just long enough for it (their silence means
  the question was not heard: it is said again, louder, sooner);
* answers that time out → a listen as long as a high quantile of the patient's answer
  latencies, at least ``LONG_LISTEN_S`` (the latencies seen were cut off by the listen);
  once the longer listen stops the time-outs, the latencies alone keep it (the quantile
  is above the default listen), so the rule does not switch on and off;
* walking away → the patient is called back at once.

Timed items (an answer with ``max_seconds``) never get another listen: their limit is
clinical.
"""

from __future__ import annotations

import math
from collections.abc import Collection

from hriplan.adaptation.profiles import TOUCH_FIRST, Mean, PatientProfile
from hriplan.adaptation.settings import LISTEN_TIMEOUT_RANGE_S, ActAdaptation, Adaptation
from hriplan.model.compiler import CompiledTask

#: How sure the posterior must be before a rule changes anything.
CONFIDENCE = 0.9
#: Rates no patient without the trait reaches (the shipped simulation's base rates are lower).
NOT_UNDERSTOOD_RATE = 0.08
TIMEOUT_RATE = 0.45
WALK_AWAY_RATE = 0.04

#: Listens of one answer kind before its own rates are used instead of the pooled ones.
MIN_KIND_LISTENS = 12

#: Louder first: a slower voice also helps but lengthens every sentence (kept for robots
#: whose volume is at its limit; the policy does not need it in simulation).
LOUDER = {"volume": 1.4}
LONG_LISTEN_S = 20.0

#: Answer latencies needed before the patient's own latency sets a listen's length.
MIN_LATENCIES = 8
#: The listen covers mean + Z sd of the patient's latencies (95 % of a normal), plus a grace.
LATENCY_Z = 1.645
LISTEN_GRACE_S = 1.0
#: The listen of an act whose task gives none (``execution.session.DEFAULT_LISTEN_TIMEOUT_S``).
DEFAULT_LISTEN_S = 15.0


def decide(
    profile: PatientProfile | None, compiled: CompiledTask, buttons: Collection[str] = ()
) -> Adaptation:
    """The adaptation of ``compiled`` for the patient of ``profile`` (none: no adaptation);
    ``buttons`` are the acts (PDDL names) whose answers the tablet shows as buttons."""
    if profile is None or profile.sessions == 0:
        return Adaptation()
    voice, touch = profile.channel("voice"), profile.channel("touch")
    # once the tablet has been offered first, how that went decides (taps after a question
    # not heard say little about a patient who will not use a tablet put in front of them)
    first = profile.channel(TOUCH_FIRST)
    offered_touch = first if first.n else touch
    acts: dict[str, ActAdaptation] = {}
    for act in compiled.interaction.all_acts():
        if act.answer is None or not act.requires_response or act.behavior:
            continue
        # a kind seen often enough speaks for itself; else the patient's pooled listens do
        kind = profile.kind(act.answer.type)
        evidence, about = (kind, f"{act.answer.type} questions")
        if kind.listens < MIN_KIND_LISTENS:
            evidence, about = (profile.overall, "questions")
        not_understood = evidence.not_understood
        settings: dict[str, object] = {}
        reasons: list[str] = []
        if not_understood.prob_above(NOT_UNDERSTOOD_RATE) >= CONFIDENCE:
            settings.update(LOUDER)
            reasons.append(f"{about} not understood {not_understood.mean:.0%} of the time")
            if act.name in buttons and offered_touch.mean >= voice.mean:
                settings["channel"] = "touch"
                reasons.append(f"touch answered {offered_touch.mean:.0%}, voice {voice.mean:.0%}")
        timeout = evidence.timeout
        latency = evidence.latency_s if evidence.latency_s.n >= MIN_LATENCIES else None
        if latency is None and profile.overall.latency_s.n >= MIN_LATENCIES:
            latency = profile.overall.latency_s
        quantile = _latency_quantile(latency)
        if act.answer.max_seconds:
            pass  # a timed item's limit is clinical
        elif timeout.prob_above(TIMEOUT_RATE) >= CONFIDENCE:
            listen = max(LONG_LISTEN_S, quantile or 0.0)
            settings["listen_timeout_s"] = min(listen, LISTEN_TIMEOUT_RANGE_S[1])
            reasons.append(f"answers to {about} time out {timeout.mean:.0%} of the time")
            if quantile is not None and quantile > LONG_LISTEN_S:
                reasons.append(f"answers take up to {quantile:.0f} s")
        elif quantile is not None and quantile > DEFAULT_LISTEN_S:
            # fewer time-outs once the listen is longer: the latencies still say it
            settings["listen_timeout_s"] = min(quantile, LISTEN_TIMEOUT_RANGE_S[1])
            reasons.append(f"answers take up to {quantile:.0f} s")
        elif "volume" in settings and quantile is not None and quantile < DEFAULT_LISTEN_S:
            settings["listen_timeout_s"] = max(quantile, LISTEN_TIMEOUT_RANGE_S[0])
            reasons.append(f"answers come within {quantile:.0f} s; silence means not heard")
        if settings:
            acts[act.name] = ActAdaptation(reasons=tuple(reasons), **settings)  # type: ignore[arg-type]
    walk = profile.walk_away
    soon = walk.prob_above(WALK_AWAY_RATE) >= CONFIDENCE
    return Adaptation(
        acts=acts,
        call_back_soon=soon,
        call_back_reason=f"walked away in {walk.mean:.0%} of questions" if soon else "",
    )


def _latency_quantile(latency: Mean | None) -> float | None:
    """A listen length covering nearly all of the patient's answer latencies (seconds,
    rounded up to half a second): mean + ``LATENCY_Z`` sd (widened for a small sample)
    plus ``LISTEN_GRACE_S``; none without enough latencies."""
    if latency is None or latency.mean is None or latency.stderr is None:
        return None
    sd = latency.stderr * math.sqrt(latency.n)
    high = latency.mean + LATENCY_Z * sd * math.sqrt(1 + 1 / latency.n) + LISTEN_GRACE_S
    return math.ceil(2 * high) / 2
