"""Whole simulated sessions: determinism per seed, every task under the paper's error model,
valid plans, the real-time driver, and the external/internal split."""

from __future__ import annotations

import asyncio

import pytest

from hriplan.errors import ExecutionError, RobotError
from hriplan.execution.executor import COMPLETED, COMPLETED_SUPERVISOR, HANDED_OVER
from hriplan.execution.journal import MemoryJournal
from hriplan.execution.replanning import problem_from_state
from hriplan.execution.session import PreparedTask, prepare, run_on_backend, run_simulated
from hriplan.execution.world import Sensed
from hriplan.model.loading import list_tasks
from hriplan.pddl.model import Atom
from hriplan.planner.api import Plan
from hriplan.planner.task import State
from hriplan.planner.validate import validate_plan
from hriplan.robots.base import Command, QueueRobotBackend, SessionInfo, VirtualRobotBackend
from hriplan.robots.sim import ErrorModel, SimulatedRobot

PAPER_TASKS = ("barthel", "mmse", "getupgo", "rehab")


def _stable(records: list[dict[str, object]]) -> list[dict[str, object]]:
    drop = {"at", "started_at", "planning_s"}
    return [{k: v for k, v in r.items() if k not in drop} for r in records]


def test_same_seed_same_session_other_seed_differs(barthel: PreparedTask) -> None:
    def journal(seed: int) -> list[dict[str, object]]:
        sink = MemoryJournal()
        run_simulated(barthel, seed=seed, journal=sink, with_scores=False)
        return _stable(sink.records)

    first = journal(11)
    assert first == journal(11)
    assert journal(12) != first


@pytest.mark.parametrize("task", PAPER_TASKS)
def test_task_runs_to_completion_under_the_error_model(task: str) -> None:
    if task not in list_tasks():
        pytest.skip(f"task {task} is not shipped yet")
    prepared = prepare(task)
    replans = 0
    for seed in range(4):
        adopted: list[tuple[State, Plan]] = []

        def keep(
            state: State, plan: Plan, cause: str, into: list[tuple[State, Plan]] = adopted
        ) -> None:
            into.append((state, plan))

        outcome = run_simulated(prepared, seed=seed, with_scores=False, plan_observer=keep)
        assert outcome.outcome in {COMPLETED, COMPLETED_SUPERVISOR}, outcome.finish.reason
        assert outcome.stats.actions >= 10
        replans += outcome.stats.replans
        compiled = prepared.compiled
        for state, plan in adopted:
            problem = problem_from_state(compiled.problem, prepared.world, state)
            report = validate_plan(compiled.domain, problem, plan)
            assert report.valid, str(report)
    assert replans > 0, "the error model should cause replanning"


def test_answers_vary_between_patients(barthel: PreparedTask) -> None:
    values = set()
    for seed in range(8):
        outcome = run_simulated(barthel, seed=seed, with_scores=False,
                                errors=ErrorModel(person_lost=0.0))  # fmt: skip
        values.add(tuple(a.value for a in outcome.answers))
    assert len(values) == 8


def test_percepts_may_only_overwrite_external_facts(mini: PreparedTask) -> None:
    world = mini.world
    state = world.initial_state
    after = world.overwrite(state, Sensed(false=frozenset({Atom("can_continue")})))
    assert not world.holds(after, Atom("can_continue"))
    assert world.holds(state, Atom("can_continue"))
    assert world.differences(state, after) == ["not (can_continue)"]
    with pytest.raises(ExecutionError, match="external"):
        world.overwrite(state, Sensed(true=frozenset({Atom("interaction_configured")})))


def test_realtime_driver_against_the_simulator(mini: PreparedTask) -> None:
    robot = SimulatedRobot(3, ErrorModel(no_answer=0.3, person_lost=1.0), horizon=6)
    journal = MemoryJournal()
    outcome = asyncio.run(run_on_backend(mini, VirtualRobotBackend(robot), journal=journal))
    assert outcome.outcome in {COMPLETED, COMPLETED_SUPERVISOR}
    assert outcome.stats.replans >= 1
    assert journal.records[0]["type"] == "session" and journal.records[-1]["type"] == "end"


class _Mute(QueueRobotBackend):
    """Accepts commands and never answers."""

    name = "mute"

    async def _send(self, command: Command) -> None:
        return None


class _Unplugged(QueueRobotBackend):
    """Works for a few commands, then the link is gone."""

    name = "unplugged"

    def __init__(self, working: int) -> None:
        super().__init__()
        self.working = working

    async def _send(self, command: Command) -> None:
        if self.working <= 0:
            raise RobotError("link down")
        self.working -= 1
        from hriplan.robots.base import Done

        self.post_nowait(Done(command_id=command.id))


def test_unresponsive_robot_is_handed_over(mini: PreparedTask) -> None:
    async def go() -> object:
        return await run_on_backend(mini, _Mute(), journal=MemoryJournal())

    outcome = asyncio.run(_with_short_timeouts(go))
    assert outcome.outcome == HANDED_OVER  # type: ignore[attr-defined]
    assert "unresponsive" in outcome.finish.reason  # type: ignore[attr-defined]


async def _with_short_timeouts(factory):  # type: ignore[no-untyped-def]
    """Run ``factory()`` with every reply deadline (acts and last words) cut to 0.2 s."""
    import dataclasses

    import hriplan.execution.drivers as drivers

    race, last_words = drivers._race_terminal, drivers._await_terminal

    async def quick_race(core, backend, command, percepts, grace_s, cancel_grace_s, result):  # type: ignore[no-untyped-def]
        short = dataclasses.replace(command, timeout_s=0.2)
        return await race(core, backend, short, percepts, 0.0, cancel_grace_s, result)

    async def quick_last_words(backend, command, percepts, grace_s, *, cap_s=None):  # type: ignore[no-untyped-def]
        return await last_words(backend, command, percepts, 0.0, cap_s=0.2)

    drivers._race_terminal = quick_race  # type: ignore[assignment]
    drivers._await_terminal = quick_last_words  # type: ignore[assignment]
    try:
        return await factory()
    finally:
        drivers._race_terminal, drivers._await_terminal = race, last_words  # type: ignore[assignment]


def test_disconnected_robot_is_handed_over_with_the_journal_intact(mini: PreparedTask) -> None:
    journal = MemoryJournal()
    outcome = asyncio.run(run_on_backend(mini, _Unplugged(working=4), journal=journal))
    assert outcome.outcome == HANDED_OVER
    assert "disconnected" in outcome.finish.reason
    kinds = [r["type"] for r in journal.records]
    assert kinds[0] == "session" and kinds[-1] == "end" and "safe_stop" in kinds
    assert kinds.count("action") >= 4  # the first commands went through


def test_absent_robot_is_a_clear_error_at_start(mini: PreparedTask) -> None:
    class Absent(QueueRobotBackend):
        name = "absent"

        async def _connect(self, session: SessionInfo) -> None:
            raise RobotError("no robot at 127.0.0.1:9559", hint="start the robot first")

    with pytest.raises(RobotError, match="no robot"):
        asyncio.run(run_on_backend(mini, Absent()))


def test_events_between_all_percept_kinds_never_crash(mini: PreparedTask) -> None:
    errors = ErrorModel(no_answer=0.3, person_lost=0.5, event_hazard=0.2, patient_returns=0.7)
    outcomes = set()
    for seed in range(40):
        outcome = run_simulated(mini, seed=seed, errors=errors, with_scores=False)
        outcomes.add(outcome.outcome)
        assert outcome.stats.actions < 500
    assert outcomes <= {COMPLETED, COMPLETED_SUPERVISOR, HANDED_OVER}


def test_pose_correction_points_at_the_wrong_arm() -> None:
    from .conftest import DATA, ScriptedRobot

    prepared = prepare(str(DATA / "mini_rehab.yaml"))
    from hriplan.robots.base import Listen, PoseObserved, RunBehavior

    def wrong_then_right(listen: Listen, tries: list[int] = [0]) -> PoseObserved:  # noqa: B006
        tries[0] += 1
        if tries[0] == 1:
            return PoseObserved(pose=listen.target, correct=False, wrong_arms=("left",),
                                command_id=listen.id)  # fmt: skip
        return PoseObserved(pose=listen.target, correct=True, hold_s=4.0, command_id=listen.id)

    robot = ScriptedRobot(answers={"arms_up_a1": [wrong_then_right]})
    from hriplan.execution.drivers import run_virtual
    from hriplan.execution.session import new_core
    from hriplan.planner.backends import get_planner

    core = new_core(prepared, get_planner("builtin"))
    drive = run_virtual(core, robot)
    assert drive.finish.outcome == COMPLETED
    listens = [c for c in robot.commands if isinstance(c, Listen)]
    assert listens[0].target == "arms_up" and ("hold_s", "3") in listens[0].details
    pointing = [
        c for c in robot.commands if isinstance(c, RunBehavior) and c.name == "point_at_arm"
    ]
    assert len(pointing) == 1 and pointing[0].arguments["arms"] == "left"
    assert [a.correct for a in core.answers] == [False, True]


@pytest.mark.parametrize("name", ["mini_rehab.yaml", "mini_tug.yaml"])
def test_sensor_tasks_run_under_their_error_models(name: str) -> None:
    from .conftest import DATA

    prepared = prepare(str(DATA / name))
    errors = ErrorModel(
        wrong_pose=0.3, stage_miss={"seated": 0.2, "walked": 0.2}, overshoot=0.2, person_lost=0.2
    )
    for seed in range(10):
        outcome = run_simulated(prepared, seed=seed, errors=errors, with_scores=False)
        assert outcome.outcome in {COMPLETED, COMPLETED_SUPERVISOR}, outcome.finish.reason


def test_sessions_are_scored_from_their_answers(barthel: PreparedTask) -> None:
    outcome = run_simulated(barthel, seed=21)
    scores = outcome.scores
    assert scores is not None and "error" not in scores, scores
    last: dict[str, float] = {}
    for answer in outcome.answers:
        if answer.value is not None:
            last[answer.act] = float(dict(answer.extra)["points"])
    assert scores["total"] == sum(last.values())
    assert scores["max"] == 100 and scores["band"]
