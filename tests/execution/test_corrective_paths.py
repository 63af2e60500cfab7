"""Scripted sessions that walk each corrective path of the paper (§3.2) through the loop."""

from __future__ import annotations

from hriplan.execution.drivers import run_virtual
from hriplan.execution.executor import COMPLETED, COMPLETED_SUPERVISOR, HANDED_OVER, Limits
from hriplan.execution.journal import MemoryJournal
from hriplan.execution.session import PreparedTask, new_core
from hriplan.planner.api import PlanStatus
from hriplan.planner.backends import get_planner
from hriplan.planner.validate import validate_plan
from hriplan.robots.base import (
    CallSupervisor,
    Failed,
    Listen,
    PersonLost,
    RobotFault,
    RunBehavior,
    Say,
    UnknownPercept,
)

from .conftest import BrokenPlanner, ScriptedRobot, answer, silence


def _run(prepared: PreparedTask, robot: ScriptedRobot, planner=None, limits=None):  # type: ignore[no-untyped-def]
    journal = MemoryJournal()
    core = new_core(prepared, planner or get_planner("builtin"), journal=journal, limits=limits)
    drive = run_virtual(core, robot)
    return core, drive, journal


def _steps(core) -> list[str]:  # type: ignore[no-untyped-def]
    return [step.name for step in core.executed]


def _replan_causes(journal: MemoryJournal) -> list[str]:
    return [r["cause"] for r in journal.records if r["type"] == "plan" and not r["initial"]]


def test_nominal_session_executes_the_nominal_plan(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"year_a1": [answer("2026")]})
    core, drive, _journal = _run(mini, robot)
    assert drive.finish.outcome == COMPLETED
    assert tuple(core.executed) == mini.nominal_plan
    assert core.stats.replans == 0
    report = validate_plan(mini.compiled.domain, mini.compiled.problem, core.executed)
    assert report.valid, str(report)
    says = [c for c in robot.commands if isinstance(c, Say)]
    assert says[0].text == "Hello, I will ask you three questions."


def test_no_answer_is_repeated_with_the_next_phrasing(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"eat_a1": [silence, answer("independent")],
                                   "year_a1": [answer("2026")]})  # fmt: skip
    core, drive, journal = _run(mini, robot)
    assert drive.finish.outcome == COMPLETED
    asked = [c for c in robot.commands if isinstance(c, Say) and c.act_id == "eat_a1"]
    assert [c.text for c in asked] == ["Can you eat alone?", "Do you eat on your own?"]
    assert [c.repetition for c in asked] == [0, 1]
    causes = _replan_causes(journal)
    assert len(causes) == 1 and "no answer to eat_a1" in causes[0]
    eat = [a for a in core.answers if a.act == "eat_a1"]
    assert [a.value for a in eat] == [None, "independent"]
    assert [a.attempt for a in eat] == [1, 2]


def test_no_answer_until_max_repetitions_raises_response_failed(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"eat_a1": [silence], "year_a1": [answer("2026")]})
    core, drive, _ = _run(mini, robot)
    steps = _steps(core)
    assert steps.count("receive-response") >= 3
    corrective = (
        "raise-response-failed-event",
        "handle-wrong-response",
        "raise-component-failed-event-max-repetitions",
        "skip-component",
    )
    for name in corrective:
        assert name in steps, name
    # a skipped component means the supervisor is called at the end
    assert steps[-1] == "finish-interaction-call-supervisor"
    assert drive.finish.outcome == COMPLETED_SUPERVISOR
    assert any(isinstance(c, CallSupervisor) for c in robot.commands)


def test_wrong_answer_gets_the_hint_then_is_accepted(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"year_a1": [answer("1999"), answer("2026")]})
    core, drive, _journal = _run(mini, robot)
    assert drive.finish.outcome == COMPLETED
    assert "validate-correction-and-hint" in _steps(core)
    hint = [c for c in robot.commands if isinstance(c, Say) and c.act_id == "year_a1_hint"]
    assert hint and hint[0].text == "Think of the last New Year's Eve."
    year = [a for a in core.answers if a.act == "year_a1"]
    assert [(a.value, a.correct) for a in year] == [(1999, False), (2026, True)]


def test_patient_leaves_is_called_back_and_the_question_is_asked_again(
    mini: PreparedTask,
) -> None:
    # command 5 is the question of "eat" (configure, intro, eat intro, eat question…)
    robot = ScriptedRobot(answers={"year_a1": [answer("2026")]}, events={5: [PersonLost()]})
    core, drive, journal = _run(mini, robot)
    assert drive.finish.outcome == COMPLETED
    steps = _steps(core)
    assert "handle-event-and-go-back" in steps
    calls = [c for c in robot.commands if isinstance(c, RunBehavior) and c.name == "call_patient"]
    assert len(calls) == 1
    # back to the restoration point: the question is asked again after the call
    kinds = [(type(c).__name__, getattr(c, "act_id", "") or getattr(c, "name", ""))
             for c in robot.commands]  # fmt: skip
    call = kinds.index(("RunBehavior", "call_patient"))
    assert ("Say", "eat_a1") in kinds[:call] and ("Say", "eat_a1") in kinds[call:]
    assert "person_lost" in _replan_causes(journal)[0]


def test_too_many_failed_components_calls_the_supervisor(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"eat_a1": [silence], "walk_a1": [silence]})
    core, drive, _ = _run(mini, robot)
    steps = _steps(core)
    assert "raise-max-component-failed-event" in steps
    assert steps[-1] == "finish-interaction-call-supervisor"
    assert drive.finish.outcome == COMPLETED_SUPERVISOR
    # the interaction ended early: the year question was never asked
    assert not any(isinstance(c, Listen) and c.act_id == "year_a1" for c in robot.commands)


def test_planner_failure_is_a_safe_stop(mini: PreparedTask) -> None:
    for planner in (BrokenPlanner(PlanStatus.TIMEOUT), BrokenPlanner(explode=True)):
        robot = ScriptedRobot()
        _core, drive, journal = _run(mini, robot, planner=planner)
        assert drive.finish.outcome == HANDED_OVER
        assert "planner" in drive.finish.reason
        kinds = [type(c) for c in robot.commands]
        assert kinds == [Say, CallSupervisor]  # tell the patient, call the supervisor
        assert any(r["type"] == "safe_stop" for r in journal.records)


def test_patient_who_never_comes_back_ends_in_a_handover(mini: PreparedTask) -> None:
    robot = ScriptedRobot(
        events={5: [PersonLost()]},
        behaviors={"call_patient": lambda c: Failed(command_id=c.id, reason="nobody came")},
    )
    _, drive, _ = _run(mini, robot)
    assert drive.finish.outcome == HANDED_OVER
    assert "behaviour failed" in drive.finish.reason
    assert isinstance(robot.commands[-1], CallSupervisor)


def test_unknown_percepts_are_ignored_and_fatal_faults_stop(mini: PreparedTask) -> None:
    noisy = ScriptedRobot(
        answers={"year_a1": [answer("2026")]},
        events={3: [UnknownPercept(type_name="laser")], 4: [RobotFault(message="wheel")]},
    )
    core, drive, _ = _run(mini, noisy)
    assert drive.finish.outcome == COMPLETED
    assert core.stats.ignored_percepts == 2
    fatal = ScriptedRobot(events={4: [RobotFault(message="motor dead", recoverable=False)]})
    _, drive, _ = _run(mini, fatal)
    assert drive.finish.outcome == HANDED_OVER and "motor dead" in drive.finish.reason


def test_action_bound_ends_a_session_that_would_not_end(mini: PreparedTask) -> None:
    robot = ScriptedRobot(answers={"year_a1": [answer("2026")]})
    _, drive, _ = _run(mini, robot, limits=Limits(max_actions=7))
    assert drive.finish.outcome == HANDED_OVER
    assert "action bound" in drive.finish.reason


def test_a_listen_ended_without_a_response_counts_as_silence(mini: PreparedTask) -> None:
    from hriplan.robots.base import Done

    def slip(listen: Listen) -> Done:
        return Done(command_id=listen.id)

    robot = ScriptedRobot(answers={"eat_a1": [slip, answer("independent")],
                                   "year_a1": [answer("2026")]})  # fmt: skip
    _core, drive, journal = _run(mini, robot)
    assert drive.finish.outcome == COMPLETED
    asked = [c for c in robot.commands if isinstance(c, Say) and c.act_id == "eat_a1"]
    assert len(asked) == 2
    assert "the robot sent no response" in _replan_causes(journal)[0]


def test_unconfirmed_answer_is_changed() -> None:
    from hriplan.execution.session import prepare

    from .conftest import DATA

    prepared = prepare(str(DATA / "mini_confirm.yaml"))
    robot = ScriptedRobot(
        answers={
            "stairs_a1": [answer("unable"), answer("independent")],
            "stairs:confirm": [answer("no")],
        }
    )
    core, drive, journal = _run(prepared, robot)
    assert drive.finish.outcome == COMPLETED
    steps = _steps(core)
    for name in ("offer-confirmation", "receive-confirmation", "offer-response-change",
                 "receive-changed-response"):  # fmt: skip
        assert name in steps, name
    confirm = [c for c in robot.commands if isinstance(c, Say) and c.act_id == "stairs:confirm"]
    assert confirm[0].text == "You answered: No. Is that right?"
    values = [(a.value, dict(a.extra).get("changed", False)) for a in core.answers]
    assert values == [("unable", False), ("independent", True)]
    assert "answer not confirmed" in _replan_causes(journal)[0]
