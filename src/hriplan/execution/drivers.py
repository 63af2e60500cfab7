"""Drivers: move commands and percepts between a ``SessionCore`` and a robot.

* ``run_virtual`` drives a ``VirtualRobot`` (the simulator) in virtual time:
  no sleeping, thousands of sessions a minute.
* ``run_realtime`` drives an asyncio ``RobotBackend`` (tablet, ROS 2, NAOqi,
  console) in real time: it never blocks on a robot action, waits for each
  command's terminal percept with a deadline (``timeout_s`` + grace), retries a
  failed send a bounded number of times, and hands the session over safely
  when the robot stops answering or disconnects.

Both hand every event that arrives in the middle of an act to the core
(``SessionCore.during``): one that changes an external fact the plan depends on
cancels the running command at once (``Cancel``) and the plan is repaired; a
``Hold`` (patient away, stop pressed, battery low, clinician's pause) waits for
the percept that ends it. The real-time driver records each *reaction time*:
from the interrupting event's arrival to the cancel sent to the robot.

Both measure the *response time* the paper reports: from the arrival of the
percept that ends a step to the dispatch of the next robot command, with
everything in between (monitoring, replanning, internal control steps) — in
wall-clock time, and in this thread's CPU time (which a busy machine does not
inflate).
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from hriplan.errors import RobotError
from hriplan.execution.executor import Decision, Finish, Hold, Interrupt, SessionCore
from hriplan.robots.base import (
    CANCEL_GRACE_S,
    CANCELLED,
    RESPONSE_GRACE_S,
    AnswerGiven,
    Command,
    Failed,
    Percept,
    PoseObserved,
    RobotBackend,
    StageDetected,
    VirtualRobot,
    is_event,
    is_terminal_for,
)

#: Terminal percepts that carry the patient's response (kept even after a cancel).
_RESPONSES = (AnswerGiven, StageDetected, PoseObserved)


@dataclass(slots=True)
class DriveResult:
    """How a driven session ended, and its response times."""

    finish: Finish
    response_ms: list[float] = field(default_factory=list)
    response_replanned: list[bool] = field(default_factory=list)
    response_cpu_ms: list[float] = field(default_factory=list)  # this thread's CPU time
    robot_seconds: float = 0.0  # virtual (simulator) or wall seconds of the session
    notes: list[str] = field(default_factory=list)
    reaction_ms: list[float] = field(default_factory=list)  # event received → cancel sent
    reaction_causes: list[str] = field(default_factory=list)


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


def run_virtual(
    core: SessionCore, robot: VirtualRobot, *, start: Decision | None = None
) -> DriveResult:
    """Run a whole session against a virtual-time robot (already connected); ``start``
    is the decision to go on from (a resumed session), else ``core.begin()``.

    Events a command's percepts carry are handed to the core as they occurred inside
    the act: an interrupting one cancels the command (``robot.cancel`` rewinds the
    virtual clock to the event's instant), and a ``Hold`` lets virtual time pass
    (``robot.wait``) — the same path as ``run_realtime``, without sleeping."""
    started_at = robot.now()
    decision: Decision = start if start is not None else core.begin()
    result = DriveResult(finish=Finish("pending", ""))
    clock = _ResponseClock(core, result)
    cancel: Callable[[int], Sequence[Percept]] | None = getattr(robot, "cancel", None)
    wait: Callable[[frozenset[str], float], Sequence[Percept]] | None = getattr(
        robot, "wait", None
    )
    while not isinstance(decision, Finish):
        if isinstance(decision, Hold):
            held = list(wait(decision.until, decision.timeout_s)) if wait is not None else []
            clock.percept_arrived()
            released = any(p.kind in decision.until for p in held)
            decision = core.release(held, timed_out=not released)
            continue
        percepts: list[Percept] = []
        interrupted: str | None = None
        for position, command in enumerate(decision.commands):
            if position == 0:
                clock.dispatching()
            performed = list(robot.perform(command))
            if position == 0:
                core.idle()  # the robot is busy: prepare ahead (not on the response path)
            for percept in performed:
                if not is_event(percept):
                    continue
                answer = core.during(percept, command)
                if isinstance(answer, Interrupt):
                    interrupted = answer.cause
                    # the other events happened inside the act too; its end is the cancel's
                    performed = [p for p in performed if p.command_id != command.id]
                    performed.extend(
                        cancel(command.id)
                        if cancel is not None
                        else [Failed(command_id=command.id, reason=CANCELLED)]
                    )
                    break
            percepts.extend(performed)
            if interrupted is not None:
                break
        if decision.commands:
            clock.percept_arrived()
        decision = core.advance(percepts, interrupted=interrupted)
    for command in decision.commands:
        robot.perform(command)
    result.finish = decision
    result.robot_seconds = robot.now() - started_at
    return result


async def run_realtime(
    core: SessionCore,
    backend: RobotBackend,
    *,
    grace_s: float = RESPONSE_GRACE_S,
    send_retries: int = 2,
    retry_delay_s: float = 0.5,
    last_words_timeout_s: float = 3.0,
    cancel_grace_s: float = CANCEL_GRACE_S,
    start: Decision | None = None,
) -> DriveResult:
    """Run a whole session against a connected real-time back end; ``start`` is the
    decision to begin with (a resumed session's, see ``execution.resume``), else
    ``core.begin()``.

    The running command's end is raced against incoming percepts: an event the core
    says interrupts (``SessionCore.during``) is answered at once with a ``Cancel``,
    the cancelled command's end is collected (``cancel_grace_s`` at most) and the
    core repairs the plan. ``Hold`` decisions wait for their releasing percept.

    Never raises for the robot's behaviour: an unresponsive or disconnected
    robot ends the session with ``Finish(handed_over)`` (journal intact).
    """
    started = time.monotonic()
    result = DriveResult(finish=Finish("pending", ""))
    clock = _ResponseClock(core, result)
    decision: Decision = start if start is not None else core.begin()
    while not isinstance(decision, Finish):
        percepts: list[Percept] = []
        failure: str | None = None
        if isinstance(decision, Hold):
            released, failure = await _await_release(backend, decision, percepts)
            if failure is not None:
                result.notes.append(failure)
                decision = core.abort(failure)
                break
            clock.percept_arrived()
            decision = core.release(percepts, timed_out=not released)
            continue
        interrupted: str | None = None
        for position, command in enumerate(decision.commands):
            if position == 0:
                clock.dispatching()
            failure = await _send_with_retries(backend, command, send_retries, retry_delay_s)
            if failure is None and position == 0:
                core.idle()  # the robot is busy: prepare ahead (not on the response path)
            if failure is None:
                failure, interrupted = await _race_terminal(
                    core, backend, command, percepts, grace_s, cancel_grace_s, result
                )
            if failure is not None or interrupted is not None:
                break
        if failure is not None:
            result.notes.append(failure)
            decision = core.abort(failure)
            break
        if decision.commands:
            clock.percept_arrived()
        decision = core.advance(percepts, interrupted=interrupted)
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


async def _race_terminal(
    core: SessionCore,
    backend: RobotBackend,
    command: Command,
    percepts: list[Percept],
    grace_s: float,
    cancel_grace_s: float,
    result: DriveResult,
) -> tuple[str | None, str | None]:
    """Collect percepts until ``command``'s terminal one, handing each event to the core
    as it arrives. Returns (failure text, interruption cause)."""
    loop = asyncio.get_running_loop()
    budget = command.timeout_s + grace_s
    deadline = loop.time() + budget
    while True:
        remaining = deadline - loop.time()
        if remaining <= 0:
            return _unresponsive(command, budget), None
        try:
            percept = await asyncio.wait_for(backend.receive(), remaining)
        except TimeoutError:
            return _unresponsive(command, budget), None
        except RobotError as error:
            return f"robot disconnected: {error.message}", None
        arrived = time.perf_counter()
        percepts.append(percept)
        # Any percept for this command ends it: a wrong kind (``done`` for a listen) is a
        # protocol slip the converter reads as "no response", not a reason to hang.
        if percept.command_id == command.id:
            return None, None
        if not is_event(percept):
            continue
        answer = core.during(percept, command)
        if not isinstance(answer, Interrupt):
            continue
        for cancel in answer.commands:
            try:
                await backend.send(cancel)
            except RobotError as error:
                result.notes.append(f"cancel not delivered: {error.message}")
        result.reaction_ms.append((time.perf_counter() - arrived) * 1000.0)
        result.reaction_causes.append(answer.cause)
        ended = await _await_terminal(
            backend, command, percepts, 0.0, cap_s=cancel_grace_s
        )
        if ended is not None and ended.startswith("robot disconnected"):
            return ended, None
        last = percepts[-1]
        if last.command_id == command.id and isinstance(last, _RESPONSES):
            return None, None  # the patient answered before the cancel arrived: keep it
        return None, answer.cause


async def _await_release(
    backend: RobotBackend, hold: Hold, percepts: list[Percept]
) -> tuple[bool, str | None]:
    """Wait for a percept that ends ``hold``: (released, failure text)."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + hold.timeout_s
    while True:
        remaining = deadline - loop.time()
        if remaining <= 0:
            return False, None
        try:
            percept = await asyncio.wait_for(backend.receive(), remaining)
        except TimeoutError:
            return False, None
        except RobotError as error:
            return False, f"robot disconnected: {error.message}"
        percepts.append(percept)
        if percept.kind in hold.until:
            return True, None


def _unresponsive(command: Command, budget: float) -> str:
    return f"robot unresponsive: no reply to {command.kind} #{command.id} in {budget:g} s"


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
            return _unresponsive(command, budget)
        try:
            percept = await asyncio.wait_for(backend.receive(), remaining)
        except TimeoutError:
            return _unresponsive(command, budget)
        except RobotError as error:
            return f"robot disconnected: {error.message}"
        percepts.append(percept)
        if is_terminal_for(percept, command) or percept.command_id == command.id:
            return None
