"""The patient tablet as a robot: a ``RobotBackend`` whose body is a browser page.

Commands go to the page as their JSON form over a WebSocket; the page answers
each with its terminal percept. The backend checks every message from the page:
a terminal percept must name a command still open and be of a type that can end
it, and the only events a tablet may raise are "I need help" and "change my
answer" — anything else is logged and ignored, never a crash.

Answers (and no-answers) are handed to ``on_answer`` the moment they arrive, so
the web app can commit them before the executor even sees them.

A ``cancel`` from the executor ends the target at once on the server side
(``failed {reason: cancelled}``; a cancelled question does not count as an
attempt) and is passed to the page, which stops speaking and closes the
question. A message the page sends that is not a valid percept gets an
``{"type": "error"}`` reply and a log line; the session goes on.
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from collections import Counter
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from hriplan.robots.base import (
    CANCELLED,
    AnswerGiven,
    Cancel,
    ClearScreen,
    Command,
    DoctorRequested,
    Failed,
    Listen,
    NoAnswer,
    Percept,
    QueueRobotBackend,
    ResponseChangeRequested,
    Say,
    SessionInfo,
    ShowOptions,
    UnknownPercept,
    is_terminal_for,
    percept_from_dict,
)

log = logging.getLogger("hriplan.web.tablet")

#: Events a patient's page may raise by itself.
TABLET_EVENTS: tuple[type[Percept], ...] = (DoctorRequested, ResponseChangeRequested)
#: Seconds past a Listen's timeout after which the server ends it itself
#: (the page went away and cannot send its own no-answer).
LISTEN_BACKSTOP_S = 2.0


class TabletLink(Protocol):
    """The page's end of the link (a Starlette WebSocket satisfies it)."""

    async def send_json(self, data: Any, mode: str = "text") -> None: ...


@dataclasses.dataclass(frozen=True, slots=True)
class TabletAnswer:
    """One answer attempt as it arrived: ``value`` ``None`` means no answer."""

    component: str
    act: str
    value: str | None
    raw: str
    attempt: int
    channel: str


class TabletBackend(QueueRobotBackend):
    """A ``RobotBackend`` whose robot is the page connected over ``attach``."""

    name = "tablet"

    def __init__(
        self,
        *,
        on_answer: Callable[[TabletAnswer], None] | None = None,
        on_command: Callable[[Command], None] | None = None,
        on_tablet_event: Callable[[Percept], None] | None = None,
        listen_timeout_s: float | None = None,
    ) -> None:
        super().__init__()
        self._on_answer = on_answer
        self._on_command = on_command
        self._on_tablet_event = on_tablet_event
        self._listen_timeout_s = listen_timeout_s
        self._link: TabletLink | None = None
        self._open: dict[int, Command] = {}
        self._opened_at: dict[int, float] = {}
        self._timers: dict[int, asyncio.TimerHandle] = {}
        self._component_of_act: dict[str, str] = {}
        self._attempts: Counter[str] = Counter()
        self._screen_text = ""
        self._screen_options: list[dict[str, str]] = []
        self._replies: set[asyncio.Task[None]] = set()
        self.session: SessionInfo | None = None

    # ------------------------------------------------------------ robot side
    @property
    def connected(self) -> bool:
        return self._link is not None

    @property
    def open_commands(self) -> list[Command]:
        return [self._open[key] for key in sorted(self._open)]

    async def _connect(self, session: SessionInfo) -> None:
        self.session = session

    async def _send(self, command: Command) -> None:
        if isinstance(command, Cancel):
            await self._cancel(command)
            return
        if isinstance(command, Listen) and self._listen_timeout_s is not None:
            command = dataclasses.replace(command, timeout_s=self._listen_timeout_s)
        self._open[command.id] = command
        self._opened_at[command.id] = asyncio.get_running_loop().time()
        if isinstance(command, Say):
            self._screen_text = command.text
            self._screen_options = []
            if command.act_id and command.component_id:
                self._component_of_act[command.act_id] = command.component_id
        elif isinstance(command, ShowOptions):
            self._screen_options = [{"value": o.value, "text": o.text} for o in command.options]
        elif isinstance(command, ClearScreen):
            self._screen_text = ""
            self._screen_options = []
        elif isinstance(command, Listen):
            self._attempts[command.act_id] += 1
            loop = asyncio.get_running_loop()
            self._timers[command.id] = loop.call_later(
                command.timeout_s + LISTEN_BACKSTOP_S, self._listen_expired, command.id
            )
        if self._on_command is not None:
            self._on_command(command)
        await self._deliver(command.to_dict())

    async def _cancel(self, cancel: Cancel) -> None:
        """End the target now and tell the page to stop speaking / close the question."""
        target = self._open.get(cancel.target_id)
        if target is None:
            return  # already ended: its terminal percept was sent
        if isinstance(target, Listen):
            self._attempts[target.act_id] -= 1  # a question cut short is not an attempt
        if isinstance(target, ShowOptions | Listen):
            self._screen_options = []
        if self._on_command is not None:
            self._on_command(cancel)
        self._finish(target, Failed(command_id=target.id, reason=CANCELLED))
        await self._deliver(cancel.to_dict())

    async def _close(self) -> None:
        for timer in self._timers.values():
            timer.cancel()
        self._timers.clear()
        self._open.clear()

    def _listen_expired(self, command_id: int) -> None:
        command = self._open.get(command_id)
        if isinstance(command, Listen):
            self._finish(command, NoAnswer(command_id=command_id, reason="tablet timeout"))

    def carry_attempts(self, attempts: Mapping[str, int]) -> None:
        """Count on from the attempts a resumed session made before (act id → attempts)."""
        for act, count in attempts.items():
            self._attempts[act] = max(self._attempts[act], count)

    # ------------------------------------------------------------- page side
    async def attach(self, link: TabletLink) -> None:
        """A page connected (or reconnected): show it what is on screen now."""
        self._link = link
        now = asyncio.get_running_loop().time()
        pending: list[dict[str, Any]] = []
        for command in self.open_commands:
            data = command.to_dict()
            if isinstance(command, Listen):
                elapsed = now - self._opened_at.get(command.id, now)
                data["timeout_s"] = max(0.5, command.timeout_s - elapsed)
            pending.append(data)
        await self._deliver(
            {
                "type": "restore",
                "text": self._screen_text,
                "options": self._screen_options,
                "pending": pending,
            }
        )

    def detach(self, link: TabletLink) -> None:
        if self._link is link:
            self._link = None

    async def notify(self, message: Mapping[str, Any]) -> None:
        """Send a non-command message to the page (status, end of session)."""
        await self._deliver(dict(message))

    def receive_from_page(self, data: Any) -> Percept | None:
        """Check one message from the page; return the percept it became, if any."""
        if not isinstance(data, dict):
            log.info("tablet sent a non-object message; ignored")
            return None
        percept = percept_from_dict(data)
        if isinstance(percept, UnknownPercept):
            log.info("tablet sent an invalid message: %.300s", percept.payload)
            self._reply_error(f"invalid message: {percept.payload[:200]}")
            return None
        if percept.command_id is None:
            if not isinstance(percept, TABLET_EVENTS):
                log.info("tablet may not raise %s; ignored", type(percept).__name__)
                return None
            if self._on_tablet_event is not None:
                self._on_tablet_event(percept)
            self.post_nowait(percept)
            return percept
        command = self._open.get(percept.command_id)
        if command is None or not is_terminal_for(percept, command):
            log.info("tablet percept %s does not end an open command; ignored", percept.kind)
            return None
        if isinstance(percept, AnswerGiven):
            # Normalise the channel: a page can only touch or type.
            channel = percept.channel if percept.channel in ("touch", "typed") else "touch"
            percept = dataclasses.replace(percept, channel=channel)
        self._finish(command, percept)
        return percept

    def fail_open_commands(self, reason: str) -> None:
        """End every open command with ``Failed`` (the session is being stopped)."""
        for command in self.open_commands:
            self._open.pop(command.id, None)
            self._opened_at.pop(command.id, None)
            timer = self._timers.pop(command.id, None)
            if timer is not None:
                timer.cancel()
            self.post_nowait(Failed(command_id=command.id, reason=reason))

    def inject(self, percept: Percept) -> None:
        """An event sensed elsewhere (the clinician's console buttons)."""
        self.post_nowait(percept)

    # --------------------------------------------------------------- helpers
    def _reply_error(self, message: str) -> None:
        """Tell the page its message was refused (best effort, never raises)."""
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            return
        task = loop.create_task(self._deliver({"type": "error", "message": message}))
        self._replies.add(task)
        task.add_done_callback(self._replies.discard)

    def _finish(self, command: Command, percept: Percept) -> None:
        self._open.pop(command.id, None)
        self._opened_at.pop(command.id, None)
        timer = self._timers.pop(command.id, None)
        if timer is not None:
            timer.cancel()
        if isinstance(command, Listen) and isinstance(percept, AnswerGiven | NoAnswer):
            self._record(command, percept)
        self.post_nowait(percept)

    def _record(self, command: Listen, percept: AnswerGiven | NoAnswer) -> None:
        if self._on_answer is None:
            return
        self._on_answer(
            TabletAnswer(
                component=self._component_of_act.get(command.act_id, command.act_id),
                act=command.act_id,
                value=percept.value if isinstance(percept, AnswerGiven) else None,
                raw=percept.raw if isinstance(percept, AnswerGiven) else "",
                attempt=self._attempts[command.act_id],
                channel=percept.channel if isinstance(percept, AnswerGiven) else "none",
            )
        )

    async def _deliver(self, data: dict[str, Any]) -> None:
        link = self._link
        if link is None:
            return
        try:
            await link.send_json(data)
        except Exception:  # the page went away; it gets a restore when it comes back
            if self._link is link:
                self._link = None
