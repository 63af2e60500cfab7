"""Drivers: move commands and percepts between a ``SessionCore`` and a robot.

* ``run_virtual`` drives a ``VirtualRobot`` (the simulator) in virtual time:
  no sleeping, thousands of sessions a minute.
* ``run_realtime`` drives an asyncio ``RobotBackend`` (tablet, ROS 2, NAOqi,
  console) in real time: it never blocks on a robot action, waits for each
  command's terminal percept with a deadline (``timeout_s`` + grace), retries a
  failed send a bounded number of times, and hands the session over safely
  when the robot stops answering or disconnects.

Both measure the *response time* the paper reports: from the arrival of the
percept that ends a step to the dispatch of the next robot command, with
everything in between (monitoring, replanning, internal control steps) — in
wall-clock time, and in this thread's CPU time (which a busy machine does not
inflate).
"""

from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass, field

from hriplan.errors import RobotError
from hriplan.execution.executor import Decision, Dispatch, Finish, SessionCore
from hriplan.robots.base import (
    RESPONSE_GRACE_S,
    Command,
    Percept,
    RobotBackend,
    VirtualRobot,
    is_terminal_for,
)


@dataclass(slots=True)
class DriveResult:
    """How a driven session ended, and its response times."""

    finish: Finish
    response_ms: list[float] = field(default_factory=list)
    response_replanned: list[bool] = field(default_factory=list)
    response_cpu_ms: list[float] = field(default_factory=list)  # this thread's CPU time
    robot_seconds: float = 0.0  # virtual (simulator) or wall seconds of the session
    notes: list[str] = field(default_factory=list)


class _ResponseClock:
    """Percept arrival → next command dispatch, flagged when a replan happened in between."""

    def __init__(self, core: SessionCore, result: DriveResult) -> None:
        self.core = core
        self.result = result
        self.arrival: float | None = None
        self.arrival_cpu = 0.0
        self.replans_at_arrival = 0

    def percept_arrived(self) -> None:
        self.arrival = time.perf_counter()
        self.arrival_cpu = time.thread_time()
        self.replans_at_arrival = self.core.stats.replans

    def dispatching(self) -> None:
        if self.arrival is None:
            return
        self.result.response_ms.append((time.perf_counter() - self.arrival) * 1000.0)
        self.result.response_cpu_ms.append((time.thread_time() - self.arrival_cpu) * 1000.0)
        self.result.response_replanned.append(self.core.stats.replans > self.replans_at_arrival)
        self.arrival = None


def run_virtual(core: SessionCore, robot: VirtualRobot) -> DriveResult:
    """Run a whole session against a virtual-time robot (already connected)."""
    start = robot.now()
    decision: Decision = core.begin()
    result = DriveResult(finish=Finish("pending", ""))
    clock = _ResponseClock(core, result)
    while isinstance(decision, Dispatch):
        percepts: list[Percept] = []
        for position, command in enumerate(decision.commands):
            if position == 0:
                clock.dispatching()
            percepts.extend(robot.perform(command))
            if position == 0:
                core.idle()  # the robot is busy: prepare ahead (not on the response path)
        if decision.commands:
            clock.percept_arrived()
        decision = core.advance(percepts)
    for command in decision.commands:
        robot.perform(command)
    result.finish = decision
    result.robot_seconds = robot.now() - start
    return result


async def run_realtime(
    core: SessionCore,
    backend: RobotBackend,
    *,
    grace_s: float = RESPONSE_GRACE_S,
    send_retries: int = 2,
    retry_delay_s: float = 0.5,
    last_words_timeout_s: float = 3.0,
) -> DriveResult:
    """Run a whole session against a connected real-time back end.

    Never raises for the robot's behaviour: an unresponsive or disconnected
    robot ends the session with ``Finish(handed_over)`` (journal intact).
    """
    started = time.monotonic()
    result = DriveResult(finish=Finish("pending", ""))
    clock = _ResponseClock(core, result)
    decision: Decision = core.begin()
    while isinstance(decision, Dispatch):
        percepts: list[Percept] = []
        failure: str | None = None
        for position, command in enumerate(decision.commands):
            if position == 0:
                clock.dispatching()
            failure = await _send_with_retries(backend, command, send_retries, retry_delay_s)
            if failure is None and position == 0:
                core.idle()  # the robot is busy: prepare ahead (not on the response path)
            if failure is None:
                failure = await _await_terminal(backend, command, percepts, grace_s)
            if failure is not None:
                break
        if failure is not None:
            result.notes.append(failure)
            decision = core.abort(failure)
            break
        if decision.commands:
            clock.percept_arrived()
        decision = core.advance(percepts)
    assert isinstance(decision, Finish)
    for command in decision.commands:  # last words: best effort, short deadline
        try:
            await asyncio.wait_for(backend.send(command), last_words_timeout_s)
            scratch: list[Percept] = []
            await _await_terminal(backend, command, scratch, 0.0, cap_s=last_words_timeout_s)
        except (RobotError, TimeoutError, OSError) as error:
            result.notes.append(f"last words not delivered: {error}")
    result.finish = decision
    result.robot_seconds = time.monotonic() - started
    return result


async def _send_with_retries(
    backend: RobotBackend, command: Command, retries: int, delay_s: float
) -> str | None:
    for attempt in range(retries + 1):
        try:
            await backend.send(command)
            return None
        except RobotError as error:
            if attempt == retries:
                return f"robot disconnected: {error.message} (after {retries + 1} tries)"
            await asyncio.sleep(delay_s * (attempt + 1))
    return None  # pragma: no cover - the loop always returns


async def _await_terminal(
    backend: RobotBackend,
    command: Command,
    percepts: list[Percept],
    grace_s: float,
    *,
    cap_s: float | None = None,
) -> str | None:
    """Collect percepts until ``command``'s terminal one; a failure text on timeout."""
    loop = asyncio.get_running_loop()
    budget = command.timeout_s + grace_s if cap_s is None else cap_s
    deadline = loop.time() + budget
    while True:
        remaining = deadline - loop.time()
        if remaining <= 0:
            return f"robot unresponsive: no reply to {command.kind} #{command.id} in {budget:g} s"
        try:
            percept = await asyncio.wait_for(backend.receive(), remaining)
        except TimeoutError:
            return f"robot unresponsive: no reply to {command.kind} #{command.id} in {budget:g} s"
        except RobotError as error:
            return f"robot disconnected: {error.message}"
        percepts.append(percept)
        # Any percept for this command ends it: a wrong kind (``done`` for a listen) is a
        # protocol slip the converter reads as "no response", not a reason to hang.
        if is_terminal_for(percept, command) or percept.command_id == command.id:
            return None
