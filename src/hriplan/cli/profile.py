"""``hriplan profile``: learn a patient's profile from journals, show it, reset it, and
run a simulated session adapted to it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hriplan.cli.web import DatabaseUrl, DataDir
from hriplan.errors import HriplanError

# The options ``hriplan run`` shares with ``profile simulate``.
ProfileFile = Annotated[
    Path | None,
    typer.Option("--profile", help="A patient profile (hriplan profile learn): adapt to it."),
]
Adapt = Annotated[
    bool,
    typer.Option("--adapt/--no-adapt", help="Adapt to the profile (--no-adapt: today's session)."),
]


def _load_or_new(path: Path, patient: str | None) -> object:
    from hriplan.adaptation.profiles import PatientProfile

    if path.exists():
        return PatientProfile.load(path)
    return PatientProfile(patient or path.stem)


def register(app: typer.Typer) -> None:
    """Add ``profile learn | show | reset | simulate``."""
    group = typer.Typer(help="Per-patient profiles and adaptation.", no_args_is_help=True)
    app.add_typer(group, name="profile")

    @group.command("learn")
    def learn_command(
        profile: Annotated[Path, typer.Argument(help="Profile file (created if missing).")],
        journals: Annotated[list[Path], typer.Argument(help="Session journals, oldest first.")],
        patient: Annotated[str | None, typer.Option(help="Patient id of a new profile.")] = None,
    ) -> None:
        """Add the sessions of some journals to a patient's profile."""
        from hriplan.adaptation.profiles import PatientProfile, kinds_of, listens_of_journal
        from hriplan.execution.journal import read_journal
        from hriplan.model.compiler import compile_task

        current = _load_or_new(profile, patient)
        assert isinstance(current, PatientProfile)
        for journal in journals:
            contents = read_journal(journal)
            header = contents.header
            compiled = compile_task(str(header["task"]), str(header.get("lang", "en")))
            listens = listens_of_journal(contents.records, kinds_of(compiled))
            current = current.learn(listens)
            typer.echo(f"{journal}: {len(listens)} listens")
        current.save(profile)
        typer.echo(f"{profile}: {current.sessions} sessions")

    @group.command("show")
    def show_command(
        profile: Annotated[Path, typer.Argument(help="Profile file.")],
        task: Annotated[str, typer.Option(help="Task whose adaptation to show.")] = "mmse",
        lang: Annotated[str, typer.Option(help="Language.")] = "en",
    ) -> None:
        """The profile's rates, and what the next session of ``task`` would adapt, and why."""
        from hriplan.adaptation.policy import decide
        from hriplan.adaptation.profiles import PatientProfile
        from hriplan.execution.session import prepare

        current = PatientProfile.load(profile)
        typer.echo(f"patient {current.patient}: {current.sessions} sessions")
        for name, behaviour in sorted(current.kinds.items()):
            rates = (
                f"no answer {behaviour.no_answer.mean:.0%}",
                f"not understood {behaviour.not_understood.mean:.0%}",
                f"timeout {behaviour.timeout.mean:.0%}",
                f"implausible {behaviour.implausible.mean:.0%}",
            )
            typer.echo(f"  {name:<12} listens {behaviour.listens:>3}  " + "  ".join(rates))
        for name, rate in sorted(current.channels.items()):
            typer.echo(f"  channel {name}: usable {rate.mean:.0%} of {rate.n:g}")
        typer.echo(f"  walks away: {current.walk_away.mean:.1%} of listens")
        prepared = prepare(task, lang)
        buttons = {n for n, a in prepared.script.acts.items() if a.options}
        lines = decide(current, prepared.compiled, buttons).summary()
        typer.echo(f"adaptation of {task}: " + ("none" if not lines else ""))
        for line in lines:
            typer.echo(f"  {line}")

    @group.command("reset")
    def reset_command(profile: Annotated[Path, typer.Argument(help="Profile file.")]) -> None:
        """Forget everything learned (the clinician's reset); the patient id stays."""
        from hriplan.adaptation.profiles import PatientProfile

        PatientProfile.load(profile).reset().save(profile)
        typer.echo(f"{profile}: reset")

    @group.command("import")
    def import_command(
        profile: Annotated[Path, typer.Argument(help="Profile file (hriplan profile learn).")],
        patient: Annotated[str, typer.Argument(help="The patient's code in the web console.")],
        db: DatabaseUrl = None,
        data_dir: DataDir = None,
    ) -> None:
        """Make a profile file the profile of a web-console patient (replacing theirs; the
        audit log records it). Their next sessions are adapted to it."""
        from dataclasses import replace

        from hriplan.adaptation.profiles import PatientProfile
        from hriplan.cli.web import _require_web_extra, _web_config

        _require_web_extra()
        from hriplan.web.storage import Store

        learned = PatientProfile.load(profile)
        config = _web_config(data_dir, db)
        store = Store(config.database_url)
        try:
            patient_id = store.patient_id(patient)
            if patient_id is None:
                raise HriplanError(f"no patient {patient!r} in {config.database_url}",
                                   hint="register the patient in the console first")
            store.save_profile(patient_id, replace(learned, patient=patient))
            store.audit(clinician=None, action="change", outcome="ok",
                        target="patient profile imported", patient_code=patient,
                        detail=f"{learned.sessions} session(s) from {profile.name}")
        finally:
            store.close()
        typer.echo(f"patient {patient}: profile of {learned.sessions} session(s) imported")

    @group.command("simulate")
    def simulate_command(
        profile: Annotated[Path, typer.Argument(help="Profile file (created if missing).")],
        task: Annotated[str, typer.Option(help="Task to run.")] = "mmse",
        seed: Annotated[int, typer.Option(help="Seed of the session.")] = 0,
        hearing: Annotated[float, typer.Option(help="Simulated hearing loss (0-1).")] = 0.0,
        slow: Annotated[bool, typer.Option(help="A slow responder.")] = False,
        wander: Annotated[float, typer.Option(help="Per-command walk-away chance.")] = 0.0,
        adapt: Adapt = True,
        journal: Annotated[Path | None, typer.Option(help="Journal file to write.")] = None,
    ) -> None:
        """One simulated session adapted to the profile; the profile then learns from it."""
        from hriplan.adaptation.profiles import PatientProfile, kinds_of, listens_of_journal
        from hriplan.adaptation.session import adaptation_for, prepare_adapted, run_patient
        from hriplan.execution.journal import Journal, MemoryJournal, TeeJournal
        from hriplan.execution.session import prepare
        from hriplan.robots.sim import PatientTraits

        if not 0 <= hearing <= 1 or not 0 <= wander <= 1:
            raise HriplanError("--hearing and --wander are chances", hint="give 0..1")
        current = _load_or_new(profile, None)
        assert isinstance(current, PatientProfile)
        base = prepare(task, "en")
        adaptation = adaptation_for(current, base) if adapt else None
        prepared = prepare_adapted(base, adaptation)
        memory = MemoryJournal()
        sink = TeeJournal(memory, Journal(journal)) if journal else memory
        traits = PatientTraits(hearing=hearing, slow=slow, wander=wander)
        try:
            outcome = run_patient(
                prepared, seed=seed, traits=traits, journal=sink, adaptation=adaptation
            )
        finally:
            sink.close()
        for line in adaptation.summary() if adaptation else []:
            typer.echo(f"adapted: {line}")
        steps = [s for s in outcome.executed if "adapt_" in s or "_soon" in s]
        typer.echo(f"plan steps carrying the adaptation: {len(steps)}")
        typer.echo(f"{outcome.outcome}: {outcome.drive.robot_seconds:.0f} s (virtual)")
        if outcome.scores and "summary" in outcome.scores:
            typer.echo(str(outcome.scores["summary"]))
        current.learn(listens_of_journal(memory.records, kinds_of(base.compiled))).save(profile)
        typer.echo(f"{profile}: learned from this session")
