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
* answers reliably quick (any patient, a consistent one too) → a listen just longer than
  the patient's answers take, never below ``QUICK_LISTEN_FLOOR_S`` nor the longest answer
  seen plus a grace, once ``MIN_QUICK_ANSWERS`` answers are known and only when it is
  clearly shorter than the task's: a patient who answers within a few seconds does not
  need 15 s of silence before the question is said again;
* walking away → the patient is called back at once.

Timed items (an answer with ``max_seconds``) never get another listen: their limit is
clinical; watched acts (stages, poses) keep theirs too (how long an answer takes says
nothing about how long a movement does).
"""

from __future__ import annotations

import math
from collections.abc import Collection

from hriplan.adaptation.profiles import TOUCH_FIRST, Mean, PatientProfile
from hriplan.adaptation.settings import LISTEN_TIMEOUT_RANGE_S, ActAdaptation, Adaptation
from hriplan.errors import HriplanError
from hriplan.model.answers import kind_of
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

#: A quick patient's listen: answered listens needed first (with n answers seen, the next
#: one is later than all of them with probability 1 / (n + 1), whatever their distribution:
#: under 5 % from 20 on, before the quantile and the grace add their margins) ...
MIN_QUICK_ANSWERS = 20
#: ... the shortest such listen: for a patient who hears well, silence may be thought (a
#: recall, a subtraction), so a second above the voice-fails floor (5 s) ...
QUICK_LISTEN_FLOOR_S = 6.0
#: ... and it must be at most this share of the task's listen (else nothing changes: a
#: second or two saved is not worth a different interaction).
QUICK_LISTEN_SHARE = 0.8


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
        # what the listen must cover: the quantile, and never less than the longest answer
        # seen plus the grace (latencies under a listen are cut off by it: without this, a
        # longer listen would shrink session by session towards the default again)
        reach = quantile
        if quantile is not None and latency is not None and latency.high is not None:
            reach = max(quantile, _half_up(latency.high + LISTEN_GRACE_S))
        if act.answer.max_seconds:
            pass  # a timed item's limit is clinical
        elif timeout.prob_above(TIMEOUT_RATE) >= CONFIDENCE:
            listen = max(LONG_LISTEN_S, reach or 0.0)
            settings["listen_timeout_s"] = min(listen, LISTEN_TIMEOUT_RANGE_S[1])
            reasons.append(f"answers to {about} time out {timeout.mean:.0%} of the time")
            if reach is not None and reach > LONG_LISTEN_S:
                reasons.append(f"answers take up to {reach:g} s")
        elif reach is not None and reach > DEFAULT_LISTEN_S:
            # fewer time-outs once the listen is longer: the latencies still say it
            settings["listen_timeout_s"] = min(reach, LISTEN_TIMEOUT_RANGE_S[1])
            reasons.append(f"answers take up to {reach:g} s")
        elif "volume" in settings and reach is not None and reach < DEFAULT_LISTEN_S:
            settings["listen_timeout_s"] = max(reach, LISTEN_TIMEOUT_RANGE_S[0])
            reasons.append(f"answers come within {reach:g} s; silence means not heard")
        elif kind_of(act.answer.type).expect == "answer":
            quick = _quick_listen(profile, act.answer.type, DEFAULT_LISTEN_S)
            if quick is not None:
                settings["listen_timeout_s"], reason = quick
                reasons.append(reason)
        if settings:
            acts[act.name] = ActAdaptation(reasons=tuple(reasons), **settings)  # type: ignore[arg-type]
    walk = profile.walk_away
    soon = walk.prob_above(WALK_AWAY_RATE) >= CONFIDENCE
    return Adaptation(
        acts=acts,
        call_back_soon=soon,
        call_back_reason=f"walked away in {walk.mean:.0%} of questions" if soon else "",
    )


def _quick_listen(
    profile: PatientProfile, kind: str, task_listen_s: float
) -> tuple[float, str] | None:
    """The listen of an act of answer ``kind`` for a patient whose answers are reliably
    quick, and why; none when the evidence is short or the saving small.

    The latencies are the kind's own once it has ``MIN_QUICK_ANSWERS`` of them, else those
    of every answered (not watched) kind pooled; the listen is the larger of the latency
    quantile (with its grace), the longest answer seen plus the grace and the floor."""
    latency = profile.kind(kind).latency_s
    if latency.n < MIN_QUICK_ANSWERS:
        latency = _answer_latencies(profile)
    if latency.n < MIN_QUICK_ANSWERS or latency.high is None:
        return None
    within = _latency_q95(latency)
    if within is None:
        return None
    listen = _half_up(
        max(within + LISTEN_GRACE_S, latency.high + LISTEN_GRACE_S, QUICK_LISTEN_FLOOR_S)
    )
    if listen > QUICK_LISTEN_SHARE * task_listen_s:
        return None
    return listen, (
        f"answers within {within:.1f} s in 95 % of {latency.n} answers (longest "
        f"{latency.high:.1f} s) → listens {listen:g} s instead of {task_listen_s:g} s"
    )


def _answer_latencies(profile: PatientProfile) -> Mean:
    """The latencies of every answer kind the patient answered (not stages or poses)."""
    pooled = Mean()
    for name, behaviour in sorted(profile.kinds.items()):
        try:
            answered = kind_of(name).expect == "answer"
        except HriplanError:  # a kind this installation does not know: not evidence here
            continue
        if answered:
            pooled = pooled.merge(behaviour.latency_s)
    return pooled


def _latency_q95(latency: Mean | None) -> float | None:
    """Mean + ``LATENCY_Z`` sd of the patient's answer latencies, widened for a small sample
    (95 % of the next answers come sooner if they are normal); none without two of them."""
    if latency is None or latency.mean is None or latency.stderr is None:
        return None
    sd = latency.stderr * math.sqrt(latency.n)
    return latency.mean + LATENCY_Z * sd * math.sqrt(1 + 1 / latency.n)


def _latency_quantile(latency: Mean | None) -> float | None:
    """A listen length covering nearly all of the patient's answer latencies (seconds,
    rounded up to half a second): ``_latency_q95`` plus ``LISTEN_GRACE_S``; none without
    enough latencies."""
    within = _latency_q95(latency)
    return None if within is None else _half_up(within + LISTEN_GRACE_S)


def _half_up(seconds: float) -> float:
    """Rounded up to half a second (what a listen is set to)."""
    return math.ceil(2 * seconds) / 2
