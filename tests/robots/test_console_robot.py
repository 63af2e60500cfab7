"""The console back end: typed answers and events become percepts."""

from __future__ import annotations

import asyncio
import io

from hriplan.robots.base import (
    AnswerGiven,
    Done,
    Expect,
    Listen,
    NoAnswer,
    Option,
    Percept,
    PersonLost,
    PoseObserved,
    Say,
    SessionInfo,
    StageDetected,
    StopPressed,
)
from hriplan.robots.console import ConsoleRobot

OPTIONS = (Option("no", "No"), Option("yes", "Yes, alone"))


def _run(lines: str, commands: list[object], until: int) -> tuple[list[Percept], list[str]]:
    printed: list[str] = []

    async def scenario() -> list[Percept]:
        robot = ConsoleRobot(io.StringIO(lines), printed.append, listen_timeout_s=2.0)
        await robot.connect(SessionInfo(session_id="c", task="barthel"))
        await asyncio.sleep(0.05)  # let the reader thread queue the typed-ahead lines
        got: list[Percept] = []
        for command in commands:
            await robot.send(command)  # type: ignore[arg-type]
        while len(got) < until:
            got.append(await asyncio.wait_for(robot.receive(), 5))
        await robot.close()
        return got

    return asyncio.run(scenario()), printed


def test_typed_answers_events_and_speech() -> None:
    got, printed = _run(
        "2\n/lost\nI am fine\n/none\n",
        [
            Say(text="Can you eat alone?", act_id="q1", id=1),
            Listen(act_id="q1", options=OPTIONS, id=2),
            Listen(act_id="q2", answer_type="text", id=3),
            Listen(act_id="q3", id=4),
        ],
        until=5,
    )
    assert Done(command_id=1) in got
    assert PersonLost() in got
    answers = [p for p in got if isinstance(p, AnswerGiven)]
    assert answers[0].value == "yes" and answers[0].channel == "typed"
    assert answers[1].value == "I am fine"
    assert NoAnswer(command_id=4, reason="no answer") in got
    assert any("Can you eat alone?" in line for line in printed)


def test_end_of_input_means_no_answer_and_stop_is_an_event() -> None:
    got, _ = _run("/stop\n", [Listen(act_id="q", options=OPTIONS, id=7)], until=2)
    assert StopPressed() in got
    assert any(isinstance(p, NoAnswer) and p.command_id == 7 for p in got)


def test_stage_and_pose_lines() -> None:
    stage = Listen(act_id="w", expect=Expect.STAGE, target="walked", id=1)
    pose = Listen(act_id="p", expect=Expect.POSE, target="arms_up", id=2)
    assert ConsoleRobot.interpret(stage, "3.5") == StageDetected(
        stage="walked", distance_m=3.5, command_id=1
    )
    assert isinstance(ConsoleRobot.interpret(stage, "/none"), NoAnswer)
    assert ConsoleRobot.interpret(pose, "left") == PoseObserved(
        pose="arms_up", correct=False, wrong_arms=("left",), command_id=2
    )
    assert ConsoleRobot.interpret(pose, "y") == PoseObserved(
        pose="arms_up", correct=True, command_id=2
    )


def test_a_whole_session_played_at_the_console() -> None:
    from pathlib import Path

    from hriplan.execution.executor import COMPLETED
    from hriplan.execution.session import prepare, run_on_backend

    mini = Path(__file__).resolve().parents[1] / "execution" / "data" / "mini.yaml"
    prepared = prepare(str(mini))
    printed: list[str] = []
    robot = ConsoleRobot(io.StringIO("2\n/none\n1\n1999\n2026\n"), printed.append,
                         listen_timeout_s=5.0)  # fmt: skip
    outcome = asyncio.run(run_on_backend(prepared, robot))
    assert outcome.outcome == COMPLETED
    values = [a.value for a in outcome.answers]
    assert values == ["independent", None, "unable", 1999, 2026]
    assert outcome.stats.replans == 2  # the silence, and the wrong year
    assert any("Think of the last New Year's Eve." in line for line in printed)
