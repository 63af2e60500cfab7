"""Does adaptation help? Simulated patients with hidden traits, with and without it.

Every patient has several sessions over time; each session runs twice on the same seed:
once as today (no adaptation) and once adapted from the profile learned from the patient's
earlier adapted sessions (the first session has no profile, so it is today's). Reported
with 95 % bootstrap confidence intervals (resampling patients): session duration (virtual
seconds), missed items (answer-taking acts without a usable answer), repetitions (a
question said again) and clinician calls; and the checks that make adaptation admissible:
consistent patients' scores unchanged, and items, their wording and their order identical
on the executed traces.
"""

from __future__ import annotations

import datetime as dt
import json
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hriplan.adaptation.policy import decide
from hriplan.adaptation.profiles import PatientProfile, kinds_of, listens_of_journal
from hriplan.adaptation.session import prepare_adapted, run_patient
from hriplan.execution.journal import MemoryJournal
from hriplan.execution.session import PreparedTask, SessionOutcome, prepare
from hriplan.robots.sim import PatientTraits

#: The population's hidden traits (name → traits); "consistent" has none.
TRAITS: Mapping[str, PatientTraits] = {
    "hearing_loss": PatientTraits(hearing=0.35),
    "slow": PatientTraits(slow=True),
    "tablet_averse": PatientTraits(hearing=0.3, tablet_averse=0.8),
    "wanderer": PatientTraits(wander=0.03),
    "consistent": PatientTraits(),
}

#: What is compared between the two arms. A clinician call is the robot's end-of-session
#: "please review" (``CallSupervisor``), which the general domain makes whenever a component
#: was skipped; ``ended_early`` counts sessions the robot gave up on (too many failed ones).
METRICS = ("duration_s", "missed_items", "repetitions", "clinician_calls", "ended_early")

TODAY = dt.date(2026, 6, 1)
NOW = dt.time(10, 0)


@dataclass(frozen=True, slots=True)
class SessionFigures:
    """What one session measured (one arm)."""

    duration_s: float
    missed_items: int
    repetitions: int
    clinician_calls: int
    ended_early: int  # 1: too many failed components, the robot gave up (and called)
    score: Any
    items: tuple[str, ...]  # acts in the order first said
    wording: tuple[tuple[str, int, str], ...]  # (act, repetition, text) said

    def to_dict(self) -> dict[str, Any]:
        return {"duration_s": round(self.duration_s, 2), "missed_items": self.missed_items,
                "repetitions": self.repetitions, "clinician_calls": self.clinician_calls,
                "ended_early": self.ended_early, "score": self.score}  # fmt: skip


def figures(
    prepared: PreparedTask, outcome: SessionOutcome, records: Sequence[Mapping[str, Any]]
) -> SessionFigures:
    """A session's figures from its outcome and journal records."""
    required = {
        act.name
        for component in prepared.compiled.interaction.nominal_components
        for act in component.acts
        if act.requires_response
    }
    usable = {a.act for a in outcome.answers if a.value is not None and a.plausible}
    items: list[str] = []
    wording: set[tuple[str, int, str]] = set()
    repetitions = calls = ended_early = 0
    for record in records:
        if record.get("type") != "action":
            continue
        if str(record.get("step", "")).startswith("(raise-max-component-failed-event"):
            ended_early = 1
        for command in record.get("commands") or ():
            kind = command.get("type")
            if kind == "call_supervisor":
                calls += 1
            elif kind == "say" and command.get("act_id"):
                act = str(command["act_id"])
                if act not in items:
                    items.append(act)
                repetition = int(command.get("repetition") or 0)
                wording.add((act, repetition, str(command.get("text", ""))))
                if repetition > 0 and act in required:
                    repetitions += 1
    summary = outcome.scores.get("summary") if outcome.scores else None
    total = outcome.scores.get("total") if outcome.scores else None
    return SessionFigures(
        duration_s=outcome.drive.robot_seconds,
        missed_items=len(required - usable),
        repetitions=repetitions,
        clinician_calls=calls,
        ended_early=ended_early,
        score={"total": total, "summary": summary},
        items=tuple(items),
        wording=tuple(sorted(wording)),
    )


def _same_items(base: SessionFigures, adapted: SessionFigures) -> bool:
    """Items, their order and their wording agree (where both said the same phrasing)."""
    common = set(base.items) & set(adapted.items)
    order_ok = [a for a in base.items if a in common] == [a for a in adapted.items if a in common]
    said = {(act, rep): text for act, rep, text in base.wording}
    words_ok = all(said.get((act, rep), text) == text for act, rep, text in adapted.wording)
    return order_ok and words_ok


def run_adaptation(
    *,
    task: str = "mmse",
    patients_per_trait: int = 6,
    sessions: int = 4,
    seed: int = 0,
    resamples: int = 2000,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the population and return the report (JSON-ready)."""
    base = prepare(task, "en", today=TODAY, now=NOW)
    kinds = kinds_of(base.compiled)
    buttons = {name for name, act in base.script.acts.items() if act.options}
    rows: list[dict[str, Any]] = []
    for trait, traits in TRAITS.items():
        for number in range(patients_per_trait):
            patient = f"{trait}-{number}"
            profile = PatientProfile(patient)
            for session in range(sessions):
                session_seed = seed + 100_003 * (len(rows) // sessions + 1) + session
                adaptation = decide(profile, base.compiled, buttons)
                adapted_task = prepare_adapted(base, adaptation)
                base_journal, adapted_journal = MemoryJournal(), MemoryJournal()
                plain = run_patient(base, seed=session_seed, traits=traits, journal=base_journal)
                adapted = run_patient(adapted_task, seed=session_seed, traits=traits,
                                      journal=adapted_journal, adaptation=adaptation)  # fmt: skip
                profile = profile.learn(listens_of_journal(adapted_journal.records, kinds))
                before = figures(base, plain, base_journal.records)
                after = figures(adapted_task, adapted, adapted_journal.records)
                rows.append({
                    "patient": patient, "trait": trait, "session": session, "seed": session_seed,
                    "adapted_acts": sum(not a.is_default for a in adaptation.acts.values()),
                    "call_back_soon": adaptation.call_back_soon,
                    "adaptation": adaptation.summary(),
                    "without": before.to_dict(), "with": after.to_dict(),
                    "same_items": _same_items(before, after),
                    "same_items_reached": set(before.items) == set(after.items),
                    "same_score": before.score == after.score,
                })  # fmt: skip
            if progress is not None:
                progress(patient)
    return report(rows, task=task, seed=seed, resamples=resamples)


def report(
    rows: Sequence[Mapping[str, Any]], *, task: str, seed: int, resamples: int
) -> dict[str, Any]:
    """Reductions with bootstrap CIs and the admissibility checks.

    The population is stratified by design (the same number of patients per trait), so the
    CIs resample patients within each trait (a stratified bootstrap: every resample is a
    population of the same make-up, and only the patients drawn vary);
    ``reduction_ci95_pooled`` resamples patients regardless of trait (a resample may hold
    twice the slow responders, whose adapted sessions are longer), for comparison."""
    patients = sorted({str(r["patient"]) for r in rows})
    by_patient = {p: [r for r in rows if r["patient"] == p] for p in patients}
    strata = [
        sorted({str(r["patient"]) for r in rows if r["trait"] == trait})
        for trait in sorted({str(r["trait"]) for r in rows})
    ]
    rng = random.Random(seed)
    out: dict[str, Any] = {
        "task": task,
        "patients": len(patients),
        "sessions": len(rows),
        "ci_method": "bootstrap of patients within traits (stratified)",
    }
    for metric in METRICS:
        out[metric] = {
            "without_mean": _mean([float(r["without"][metric]) for r in rows]),
            "with_mean": _mean([float(r["with"][metric]) for r in rows]),
            "reduction": _reduction(rows, metric),
            "reduction_ci95": _ci(by_patient, strata, metric, rng, resamples),
            "reduction_ci95_pooled": _ci(by_patient, [patients], metric, rng, resamples),
        }
    # like for like: the sessions whose two arms reached the same items (in the others the
    # unadapted arm ended early, after too many failed components, so it is shorter)
    same = [r for r in rows if r["same_items_reached"]]
    same_by_patient = {p: [r for r in same if r["patient"] == p] for p in patients}
    out["duration_same_items"] = {
        "sessions": len(same),
        "reduction": _reduction(same, "duration_s"),
        "reduction_ci95": _ci(same_by_patient, strata, "duration_s", rng, resamples),
    }
    # the same, per trait: where adaptation saves time, and where completing more items costs it
    out["duration_by_trait"] = {}
    for trait in sorted({str(r["trait"]) for r in rows}):
        group = sorted({str(r["patient"]) for r in rows if r["trait"] == trait})
        chosen = [r for r in rows if r["trait"] == trait]
        out["duration_by_trait"][trait] = {
            "without_mean": _mean([float(r["without"]["duration_s"]) for r in chosen]),
            "with_mean": _mean([float(r["with"]["duration_s"]) for r in chosen]),
            "reduction": _reduction(chosen, "duration_s"),
            "reduction_ci95": _ci(by_patient, [group], "duration_s", rng, resamples),
        }
    out["duration_reduction_ci95"] = out["duration_s"]["reduction_ci95"]
    out["missed_items_reduction_ci95"] = out["missed_items"]["reduction_ci95"]
    out["by_trait"] = {
        trait: {
            metric: _reduction([r for r in rows if r["trait"] == trait], metric)
            for metric in METRICS
        }
        for trait in sorted({str(r["trait"]) for r in rows})
    }
    # sessions run with some adaptation, per trait (the first of each patient cannot be)
    out["adapted_sessions_by_trait"] = {
        trait: sum(bool(r["adapted_acts"] or r["call_back_soon"]) for r in rows
                   if r["trait"] == trait)
        for trait in sorted({str(r["trait"]) for r in rows})
    }  # fmt: skip
    consistent = [r for r in rows if r["trait"] == "consistent"]
    out["consistent_sessions"] = len(consistent)
    out["consistent_score_changes"] = sum(not r["same_score"] for r in consistent)
    out["consistent_adapted_sessions"] = sum(
        bool(r["adapted_acts"] or r["call_back_soon"]) for r in consistent
    )
    out["item_order_changes"] = sum(not r["same_items"] for r in rows)
    # sessions where one arm reached items the other did not (an early end: not an order change)
    out["items_reached_differ"] = sum(not r["same_items_reached"] for r in rows)
    out["rows"] = list(rows)
    return out


def _ci(
    by_patient: Mapping[str, Sequence[Mapping[str, Any]]],
    strata: Sequence[Sequence[str]],
    metric: str,
    rng: random.Random,
    resamples: int,
) -> list[float]:
    """The 95 % percentile bootstrap interval of ``metric``'s reduction, resampling patients
    with replacement within each stratum (one stratum: a plain bootstrap of patients)."""
    draws = sorted(
        _reduction([r for group in strata for p in rng.choices(group, k=len(group))
                    for r in by_patient[p]], metric)
        for _ in range(resamples)
    )  # fmt: skip
    return [draws[int(0.025 * len(draws))], draws[int(0.975 * len(draws)) - 1]]


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values) if values else 0.0


def _reduction(rows: Sequence[Mapping[str, Any]], metric: str) -> float:
    """1 - total with / total without (positive: adaptation reduced it)."""
    without = sum(float(r["without"][metric]) for r in rows)
    with_ = sum(float(r["with"][metric]) for r in rows)
    return 0.0 if without == 0 else 1.0 - with_ / without


def write_outputs(result: Mapping[str, Any], json_path: Path, plots: Path | None) -> list[Path]:
    """The JSON report, and bar plots of the reductions per trait when matplotlib is there."""
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(result, indent=2, default=str) + "\n", encoding="utf-8")
    written = [json_path]
    if plots is None:
        return written
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return written
    plots.mkdir(parents=True, exist_ok=True)
    traits = list(result["by_trait"])
    metrics = METRICS
    figure, axes = plt.subplots(1, len(metrics), figsize=(14, 3.5), sharey=False)
    for axis, metric in zip(axes, metrics, strict=True):
        values = [100 * result["by_trait"][t][metric] for t in traits]
        errors = None
        if metric == "duration_s":  # each trait's own 95 % CI
            cis = [result["duration_by_trait"][t]["reduction_ci95"] for t in traits]
            errors = [
                [v - 100 * low for v, (low, _) in zip(values, cis, strict=True)],
                [100 * high - v for v, (_, high) in zip(values, cis, strict=True)],
            ]
        axis.bar(traits, values, yerr=errors, capsize=3)
        axis.axhline(0, color="black", linewidth=0.8)
        low, high = result[metric]["reduction_ci95"]
        axis.set_title(f"{metric}: {100 * result[metric]['reduction']:.0f} % "
                       f"[{100 * low:.0f}, {100 * high:.0f}]", fontsize=9)  # fmt: skip
        axis.set_ylabel("reduction with adaptation (%)")
        axis.tick_params(axis="x", rotation=45, labelsize=8)
    figure.tight_layout()
    path = plots / "adaptation_reductions.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    written.append(path)
    return written
