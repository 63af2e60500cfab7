"""``hriplan run``, ``demo`` and ``replay``: sessions (``experiment`` is in ``cli.experiment``)."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

import typer

from hriplan.cli.profile import Adapt, ProfileFile
from hriplan.errors import HriplanError
from hriplan.execution.journal import Journal, JournalSink, NullJournal, TeeJournal
from hriplan.execution.view import describe

STYLES: Mapping[str, str] = {
    "say": "bold",
    "listen": "dim",
    "behavior": "cyan",
    "supervisor": "bold magenta",
    "answer": "green",
    "event": "yellow",
    "replan": "blue",
    "stop": "bold red",
}


class LiveView:
    """Prints the session as it happens (a journal sink, so it sees what the journal sees)."""

    def __init__(self, *, speech: bool = True) -> None:
        from rich.console import Console

        self.console = Console(highlight=False)
        self.speech = speech

    def write(self, record: Mapping[str, Any]) -> None:
        for line in describe(record, speech=self.speech):
            self.console.print(line.text, style=STYLES.get(line.kind, ""), markup=False)

    def close(self) -> None:
        """Nothing to release."""


class Pacer:
    """Slows a simulated session down to a pace a person can follow (after each step)."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds

    def write(self, record: Mapping[str, Any]) -> None:
        if record.get("type") == "action" and record.get("commands"):
            time.sleep(self.seconds)

    def close(self) -> None:
        """Nothing to release."""


def default_journal_path(task: str, session_hint: str) -> Path:
    """``<user data dir>/journals/<task>-<utc time>-<hint>.jsonl``."""
    from platformdirs import user_data_dir

    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    safe = "".join(ch if ch.isalnum() else "_" for ch in Path(task).stem)
    return Path(user_data_dir("hriplan")) / "journals" / f"{safe}-{stamp}-{session_hint}.jsonl"


def _planner(name: str, command: str | None) -> Any:
    from hriplan.planner.backends import get_planner

    if name == "cmd":
        return get_planner("cmd", template=command)
    return get_planner(name)


def _print_result(outcome: Any, journal_path: Path | None) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(highlight=False)
    scores = outcome.scores
    missing = list(scores.get("unanswered") or ()) if scores and "error" not in scores else []
    incomplete = bool(missing) or outcome.finish.outcome == "handed_over"
    shown = f"{outcome.finish.outcome}, INCOMPLETE" if incomplete else outcome.finish.outcome
    table = Table(title=f"{outcome.task}: {shown}", show_header=False)
    reason = outcome.finish.reason
    if incomplete and reason == "goal reached":  # the goal, but not every item answered
        called = outcome.finish.outcome == "completed_supervisor"
        reason = ("the supervisor was called with" if called else "ended with") + (
            f" {len(missing)} item(s) unanswered"
        )
    table.add_row("outcome", f"{shown} ({reason})")
    if missing:
        table.add_row("missing items", ", ".join(missing))
    table.add_row("actions executed", str(outcome.stats.actions))
    table.add_row("replans", str(outcome.stats.replans))
    responses = sorted(outcome.drive.response_ms)
    if responses:
        median = responses[len(responses) // 2]
        table.add_row("response time", f"median {median:.3f} ms, max {responses[-1]:.2f} ms")
    answered = [a for a in outcome.answers if a.value is not None]
    table.add_row(
        "answers", f"{len(answered)} given, {len(outcome.answers) - len(answered)} missed"
    )
    if scores and "error" in scores:
        table.add_row("score", str(scores["error"]))
    elif scores:
        for key in ("total", "max", "band", "interpretation", "summary"):
            if key in scores and scores[key] not in (None, ""):
                value = str(scores[key])
                if incomplete and key == "total":
                    value += " (partial)"
                elif incomplete and key in ("band", "interpretation"):
                    value += " (provisional: the session is incomplete)"
                table.add_row(key, value)
    else:
        table.add_row("score", "not available (no hriplan.clinical.score_session in this build)")
    if journal_path is not None:
        table.add_row("journal", str(journal_path))
    console.print(table)


ROBOTS = ("sim", "console", "voice", "ros2", "naoqi")


class _WithHeader:
    """A journal sink whose session record also carries ``extra`` (the adaptation)."""

    def __init__(self, inner: JournalSink, extra: Mapping[str, Any]) -> None:
        self.inner = inner
        self.extra = extra

    def write(self, record: Mapping[str, Any]) -> None:
        self.inner.write({**record, **self.extra} if record.get("type") == "session" else record)

    def close(self) -> None:
        self.inner.close()


def _backend_for(robot: str, prepared: Any, listen_timeout_s: float | None, url: str | None) -> Any:
    """The real-time back end called ``robot`` (extras are imported only when chosen)."""
    if robot == "console":
        from hriplan.robots.console import ConsoleRobot

        return ConsoleRobot(listen_timeout_s=listen_timeout_s or 300.0)
    if robot == "voice":
        from hriplan.robots.voice import VoiceRobot

        return VoiceRobot()
    if robot == "ros2":
        from hriplan.robots.ros2 import Ros2Robot

        return Ros2Robot(namespace=url) if url else Ros2Robot()
    if robot == "naoqi":
        from hriplan.robots.naoqi import NaoqiRobot

        return NaoqiRobot(url) if url else NaoqiRobot()
    raise HriplanError(
        f"unknown robot {robot!r}",
        hint=f"use one of: {', '.join(ROBOTS)} (the tablet runs with `hriplan serve`)",
    )


def run_session(
    task: str,
    *,
    robot: str = "sim",
    seed: int = 0,
    lang: str = "en",
    planner: str = "builtin",
    planner_cmd: str | None = None,
    journal: Path | None = None,
    write_journal: bool = True,
    quiet: bool = False,
    listen_timeout_s: float | None = None,
    pace_s: float = 0.0,
    robot_url: str | None = None,
    profile: Path | None = None,
    adapt: bool = True,
) -> int:
    """Run one session with the live view; the exit code (0 completed, 1 handed over).
    With ``profile`` (and ``adapt``) the task is compiled with that patient's adaptation."""
    from hriplan.execution.session import prepare, run_on_backend, run_simulated

    planner_obj = _planner(planner, planner_cmd)
    prepared = prepare(task, lang, planner_obj)
    header: dict[str, Any] = {}
    if profile is not None and adapt:
        from hriplan.adaptation.profiles import PatientProfile
        from hriplan.adaptation.session import adaptation_for, prepare_adapted

        adaptation = adaptation_for(PatientProfile.load(profile), prepared)
        prepared = prepare_adapted(prepared, adaptation, planner_obj)
        lines = adaptation.summary()
        for line in lines or ["nothing: the profile shows no need"]:
            typer.echo(f"adapted: {line}")
        if lines:
            header["adaptation"] = {**adaptation.to_dict(), "summary": lines}
    journal_path = journal
    if write_journal and journal_path is None:
        journal_path = default_journal_path(task, f"{robot}{seed if robot == 'sim' else ''}")
    file_sink: JournalSink = (
        Journal(journal_path) if write_journal and journal_path else NullJournal()
    )
    sinks: list[JournalSink] = [_WithHeader(file_sink, header) if header else file_sink]
    if not quiet:
        sinks.append(LiveView(speech=robot != "console"))
    if pace_s > 0:
        sinks.append(Pacer(pace_s))
    sink = TeeJournal(*sinks)
    try:
        if robot == "sim":
            outcome = run_simulated(
                prepared, seed=seed, planner=planner_obj, planner_name=planner, journal=sink
            )
        else:
            backend = _backend_for(robot, prepared, listen_timeout_s, robot_url)
            outcome = asyncio.run(
                run_on_backend(
                    prepared, backend, planner=planner_obj, planner_name=planner, journal=sink
                )
            )
    finally:
        sink.close()
    _print_result(outcome, journal_path if write_journal else None)
    return 0 if outcome.finish.outcome != "handed_over" else 1


#: Options that ``run`` and ``resume`` share.
RobotUrl = Annotated[
    str | None,
    typer.Option(help="naoqi: the robot's URL (tcp://host:9559); ros2: the namespace."),
]
ListenTimeout = Annotated[
    float | None,
    typer.Option(help="Console: seconds to wait for a typed answer (default 300)."),
]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="Only the result.")]


def register(app: typer.Typer) -> None:
    """Add run, demo and replay to the CLI."""

    @app.command("run")
    def run_command(
        task: Annotated[
            str, typer.Argument(help="Shipped task name (barthel, mmse…) or a task file.")
        ],
        robot: Annotated[
            str,
            typer.Option(
                help="sim (simulated patient), console (you play the patient), voice, ros2, naoqi."
            ),
        ] = "sim",
        robot_url: RobotUrl = None,
        seed: Annotated[int, typer.Option(help="Seed of the simulated patient.")] = 0,
        lang: Annotated[str, typer.Option(help="Session language (en, es).")] = "en",
        planner: Annotated[str, typer.Option(help="builtin, enhsp, kairos or cmd.")] = "builtin",
        planner_cmd: Annotated[
            str | None,
            typer.Option(
                help="Command template for --planner cmd, e.g. 'ff -o {domain} -f {problem}'."
            ),
        ] = None,
        journal: Annotated[
            Path | None, typer.Option(help="Journal file (default: in the user data directory).")
        ] = None,
        no_journal: Annotated[
            bool, typer.Option("--no-journal", help="Do not write a journal.")
        ] = False,
        quiet: Quiet = False,
        listen_timeout: ListenTimeout = None,
        pace: Annotated[
            float,
            typer.Option(help="Seconds to pause after each spoken line (to follow a simulation)."),
        ] = 0.0,
        profile: ProfileFile = None,
        adapt: Adapt = True,
    ) -> None:
        """Run one session of TASK and show it live; ends with the scored result."""
        code = run_session(
            task, robot=robot, seed=seed, lang=lang, planner=planner, planner_cmd=planner_cmd,
            journal=journal, write_journal=not no_journal, quiet=quiet,
            listen_timeout_s=listen_timeout, pace_s=pace, robot_url=robot_url,
            profile=profile, adapt=adapt,
        )  # fmt: skip
        raise typer.Exit(code)

    @app.command("demo")
    def demo_command(
        seed: Annotated[int, typer.Option(help="Seed of the simulated patient.")] = 1,
        lang: Annotated[str, typer.Option(help="en or es.")] = "en",
        journal: Annotated[
            Path | None, typer.Option(help="Journal file (default: in the user data directory).")
        ] = None,
        pace: Annotated[float, typer.Option(help="Seconds to pause after each spoken line.")] = 0.0,
    ) -> None:
        """A simulated Barthel index session, end to end, with the score."""
        code = run_session(
            "barthel", robot="sim", seed=seed, lang=lang, journal=journal, pace_s=pace
        )
        raise typer.Exit(code)

    @app.command("replay")
    def replay_command(
        journal: Annotated[Path, typer.Argument(help="A session journal (.jsonl).")],
    ) -> None:
        """Re-run a session on its recorded percepts; exit 0 when it reaches the same result."""
        from hriplan.execution.replay import replay_journal

        report = replay_journal(journal)
        typer.echo(report.summary())
        raise typer.Exit(0 if report.ok else 1)

    @app.command("resume")
    def resume_command(
        journal: Annotated[
            Path, typer.Argument(help="The journal of a session cut short (.jsonl).")
        ],
        robot: Annotated[
            str,
            typer.Option(
                help="Who answers the rest: sim (simulated patient), console, voice, ros2, "
                "naoqi (a web session resumes from the console's session page)."
            ),
        ] = "sim",
        robot_url: RobotUrl = None,
        seed: Annotated[
            int | None, typer.Option(help="Seed of the simulated patient for the rest.")
        ] = None,
        listen_timeout: ListenTimeout = None,
        quiet: Quiet = False,
    ) -> None:
        """Resume an interrupted session from its journal: the answers given are kept, the
        act that was running is asked again, then the rest; the journal is appended to."""
        from hriplan.execution.resume import resume_on_backend, resume_simulated

        if robot == "sim":
            outcome = resume_simulated(journal, seed=seed)
        else:
            if seed is not None:
                raise HriplanError("--seed is for the simulated patient (--robot sim)")
            backend = _backend_for(robot, None, listen_timeout, robot_url)
            sinks: list[JournalSink] = [] if quiet else [LiveView(speech=robot != "console")]
            outcome = asyncio.run(resume_on_backend(journal, backend, sinks=sinks))
        _print_result(outcome, journal)
        raise typer.Exit(0 if outcome.finish.outcome != "handed_over" else 1)
