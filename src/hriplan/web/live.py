"""Live sessions: one per patient tablet, each driven by the real-time executor.

``SessionManager`` owns the sessions of this server process. A ``LiveSession``
pairs with one tablet (one-time code), runs the executor with a ``TabletBackend``
when the clinician starts it, commits every answer and journal record as it
arrives, and pushes a state snapshot to the consoles watching it.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import time
from collections import deque
from collections.abc import Mapping
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fastapi import WebSocket, WebSocketDisconnect
from jinja2 import Environment

from hriplan.errors import HriplanError
from hriplan.execution.executor import Hold
from hriplan.execution.view import answer_line, describe
from hriplan.robots.base import (
    BatteryLow,
    CallSupervisor,
    Command,
    DoctorRequested,
    Listen,
    Percept,
    PersonDetected,
    PersonLost,
    RunBehavior,
    Say,
    ShowOptions,
    StopPressed,
)
from hriplan.web import adapt, auth, catalog, protocol, runner
from hriplan.web.adapt import SessionAdaptation
from hriplan.web.config import WebConfig
from hriplan.web.metrics import ServerMetrics
from hriplan.web.storage import FINAL_STATUSES, LIVE_STATUSES, AnswerView, Store, utcnow
from hriplan.web.tablet import TabletAnswer, TabletBackend

if TYPE_CHECKING:
    from hriplan.execution.resume import Resumption

log = logging.getLogger("hriplan.web.live")

TEMPLATE_DIR = Path(__file__).resolve().parent / "templates"
TIMELINE_LENGTH = 300
PLAN_AHEAD_SHOWN = 40
STOP_GRACE_S = 5.0
#: Console pushes are coalesced: at most one per session per interval, sent after the
#: burst of changes one answer causes (so never in the middle of answer → next question).
PUBLISH_INTERVAL_S = 0.25
REFUSALS_LOGGED = 20

INJECTABLE: Mapping[str, type[Percept]] = {
    "person_lost": PersonLost,
    "person_detected": PersonDetected,
    "battery_low": BatteryLow,
    "stop": StopPressed,
}


class SessionControlError(HriplanError):
    """A control that does not fit the session's state (start twice, no tablet…)."""


class LiveSession:
    """One session while it can still run; retired to storage when it ends."""

    def __init__(
        self,
        manager: SessionManager,
        *,
        session_id: str,
        task_name: str,
        task_yaml: str,
        language: str,
        pairing_code: str,
        resumption: Resumption | None = None,
        adaptation: SessionAdaptation | None = None,
    ) -> None:
        self.manager = manager
        #: An interrupted session resumed: the executor's state restored from the journal.
        self.resumption = resumption
        self.session_id = session_id
        self.task_name = task_name
        self.task_yaml = task_yaml
        self.language = language
        self.pairing_code: str | None = pairing_code
        self.tablet_token: str | None = None
        self.status = "waiting"
        self.end_reason: str | None = None
        self.component = ""
        self.act = ""
        self.text = ""
        self.actions = 0
        self.commands_sent = 0
        self.replans: list[dict[str, Any]] = []
        self.plan_ahead: list[str] = []
        self.timeline: deque[dict[str, Any]] = deque(maxlen=TIMELINE_LENGTH)
        self.alerts: list[str] = []
        self._seq = 0
        self._refused = 0  # tablet frames refused at the edge
        self._started = time.monotonic()
        self._task: asyncio.Task[None] | None = None
        self._watchers: set[WebSocket] = set()
        self._publish_pending = False
        self._broadcasting: asyncio.Future[None] | None = None
        self._result_html: str | None = None  # rendered again only when answers change
        self._answers: list[AnswerView] = []  # as stored, kept to render the live result
        self._labels: dict[str, catalog.ItemLabel] | None = None
        self._plan_stale = False  # the plan ahead is told again only when a console looks
        self._pending_answers: deque[tuple[concurrent.futures.Future[None], TabletAnswer]] = (
            deque()
        )
        self._tablet_socket: WebSocket | None = None
        config = manager.config
        self.backend = TabletBackend(
            on_answer=self._on_answer,
            on_command=self._on_command,
            on_tablet_event=self._on_tablet_event,
            listen_timeout_s=config.listen_timeout_s,
        )
        self.control = runner.SessionControl()
        self.core: Any = None  # the executor's SessionCore while the session runs
        self.compiled: Any = None  # the CompiledTask, to tell the plan ahead as dialogue
        # The patient's adaptation the task is compiled with (None: today's session).
        self.adaptation = adaptation.adaptation if adaptation is not None else None
        self.adaptation_header = adaptation.header() if adaptation is not None else {}
        for line in adaptation.lines if adaptation is not None else ():
            items = ", ".join(line["items"])
            self.note("status", f"adapted: {items + ': ' if items else ''}{line['change']} "
                                f"because {line['because']}")
        if resumption is not None:
            self._carry_on(resumption)

    def _carry_on(self, resumption: Resumption) -> None:
        """Take over what the interrupted run left: the stored answers (the live result),
        the journal's record count (the database's ``seq`` goes on), the attempts made."""
        self._seq = resumption.records_kept
        self._answers = self.store.answers(self.session_id)
        attempts: dict[str, int] = {}
        for answer in self._answers:
            if answer.act:
                attempts[answer.act] = max(attempts.get(answer.act, 0), answer.attempt)
        self.backend.carry_attempts(attempts)
        self.core, self.compiled = resumption.core, resumption.prepared.compiled
        point = resumption.point
        self.component = point.component or ""
        where = f", at {self._title(point.component)}" if point.component else ""
        self.note("status", f"interrupted session resumed: {point.answers} answer(s) kept"
                  f"{where}; the question that was open is asked again")

    # ----------------------------------------------------------- controls
    @property
    def store(self) -> Store:
        return self.manager.store

    async def start(self) -> None:
        if self.status != "waiting":
            raise SessionControlError(f"the session is {self.status}, it cannot start again")
        if not self.backend.connected:
            raise SessionControlError(
                "no tablet is connected", hint="open /tablet on the tablet and type the code"
            )
        held = self.resumption is not None and isinstance(self.resumption.decision, Hold)
        # A session resumed while it was holding (paused, patient away…) holds again: the
        # console's Resume ends it, as it ends every hold.
        self.status = "paused" if held else "running"
        self.store.set_status(self.session_id, "running")
        if held:
            self.store.set_status(self.session_id, "paused")
        self.note("status", "session started" + (
            "; it was on hold when it stopped: press Resume to go on" if held else ""))
        await self.backend.notify({"type": "status", "status": self.status})
        self._task = asyncio.create_task(self._drive(), name=f"session-{self.session_id}")
        self.publish()

    async def pause(self) -> None:
        if self.status != "running":
            raise SessionControlError(f"the session is {self.status}; only a running one pauses")
        self.control.pause()
        self.status = "paused"
        self.store.set_status(self.session_id, "paused")
        self.note("status", "paused by the clinician")
        await self.backend.notify({"type": "status", "status": "paused"})
        self.publish()

    async def resume(self) -> None:
        if self.status != "paused":
            raise SessionControlError(f"the session is {self.status}, not paused")
        self.control.resume()
        self.status = "running"
        self.store.set_status(self.session_id, "running")
        self.note("status", "resumed by the clinician")
        await self.backend.notify({"type": "status", "status": "running"})
        self.publish()

    async def stop(self, reason: str) -> None:
        """End the session now (the clinician's stop): no further command is sent."""
        if self.status in FINAL_STATUSES:
            return
        self.note("status", reason)
        if self._task is None:
            await self._finish("stopped", reason, result=None)
            return
        self.control.stop(reason)
        # End what the robot is doing now, so the driver need not wait for a timeout.
        self.backend.fail_open_commands(reason)
        try:
            await asyncio.wait_for(asyncio.shield(self._task), STOP_GRACE_S)
        except TimeoutError:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await self._task
            if self.status not in FINAL_STATUSES:
                await self._finish("stopped", reason, result=None)

    async def inject(self, event: str) -> None:
        percept_type = INJECTABLE.get(event)
        if percept_type is None:
            raise SessionControlError(
                f"unknown event {event!r}", hint="one of: " + ", ".join(sorted(INJECTABLE))
            )
        if self.status not in ("running", "paused"):
            raise SessionControlError("events can only be injected into a running session")
        self.note("inject", f"clinician injected {event}")
        self.backend.inject(percept_type())
        self.publish()

    # ------------------------------------------------------------- tablet
    async def attach_tablet(self, websocket: WebSocket) -> None:
        """Serve one tablet connection until it closes; a newer one replaces it.

        No frame can end this loop but a disconnect: each is checked by
        ``protocol.parse_frame``; a bad one gets an ``error`` reply and a log line.
        """
        previous = self._tablet_socket
        self._tablet_socket = websocket
        if previous is not None:
            self.backend.detach(previous)
            with contextlib.suppress(Exception):
                await previous.close(code=4409)
        await self.backend.attach(websocket)
        await self.backend.notify({"type": "status", "status": self.status})
        self.note("tablet", "tablet connected")
        self.publish()
        link = _Heartbeat(websocket, self.manager.config.heartbeat_s)
        try:
            while True:
                frame = await websocket.receive()
                if frame["type"] == "websocket.disconnect":
                    break
                link.seen()
                reply = self.receive_frame(frame.get("text"), frame.get("bytes"))
                if reply is not None:
                    await _send_quietly(websocket, reply)
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            link.stop()
            self.backend.detach(websocket)
            if self._tablet_socket is websocket:
                self._tablet_socket = None
                self.note("tablet", "tablet disconnected")
                self.publish()

    def receive_frame(self, text: str | None, data: bytes | None = None) -> dict[str, Any] | None:
        """Handle one frame from the tablet; the reply to send back, if any."""
        try:
            message = protocol.parse_frame(text, data)
        except protocol.BadMessage as bad:
            self._refused += 1
            if self._refused <= REFUSALS_LOGGED or self._refused % REFUSALS_LOGGED == 0:
                # A flooding page must not flood the log: the first ones, then one in 20.
                log.warning("session %s: tablet message refused (%d so far): %s",
                            self.session_id, self._refused, bad.reason)
            return bad.reply()
        percept = message.to_percept()
        if percept is None or self.status in FINAL_STATUSES:
            return None
        try:
            accepted = self.backend.receive_from_page(percept.to_dict())
        except Exception:  # a bug behind the edge must not end the session either
            log.exception("session %s: tablet message %s failed", self.session_id, percept.kind)
            return {"type": "error", "error": "the server could not handle this message"}
        if accepted is None:
            return {
                "type": "error",
                "error": "ignored: it does not end an open command",
                "received_type": percept.kind,
            }
        self.note("percept", _describe_percept(accepted))
        self.publish()
        return None

    def drop_tablet(self) -> asyncio.Future[None] | None:
        """Disconnect the paired tablet (its pairing was revoked); the close, if any."""
        socket = self._tablet_socket
        if socket is None:
            return None
        self.backend.detach(socket)
        self._tablet_socket = None
        return asyncio.ensure_future(socket.close(code=4401))

    async def interrupt(self, reason: str) -> None:
        """The server is stopping: end the run now; every answer is already stored."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await self._task
        with contextlib.suppress(Exception):
            await self._finish("interrupted", reason, result=None)

    # -------------------------------------------------------- console view
    async def watch(self, websocket: WebSocket) -> None:
        """Serve one console until it goes; pings let it notice a dead server."""
        self._watchers.add(websocket)
        link = _Heartbeat(websocket, self.manager.config.heartbeat_s, close_when_silent=False)
        try:
            await websocket.send_json({"type": "state", "state": self.snapshot()})
            while True:
                await websocket.receive_text()
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            link.stop()
            self._watchers.discard(websocket)

    def snapshot(self) -> dict[str, Any]:
        if self._plan_stale:
            self._plan_stale = False
            self._refresh_plan()
        return {
            "session_id": self.session_id,
            "status": self.status,
            "end_reason": self.end_reason,
            "pairing_code": self.pairing_code,
            "paired": self.tablet_token is not None,
            "tablet_connected": self.backend.connected,
            "component": self.component,
            "component_title": self._title(self.component),
            "act": self.act,
            "text": self.text,
            "actions": self.actions,
            "replans": self.replans,
            "plan_ahead": self.plan_ahead[:PLAN_AHEAD_SHOWN],
            "timeline": list(self.timeline),
            "alerts": self.alerts,
            "result_html": self._result(),
            "completeness": (
                {"state": "in_progress", "missing": []}
                if self.status in LIVE_STATUSES
                else self.manager.completeness(self.session_id)
            ),
        }

    def _result(self) -> str:
        if self._result_html is None:
            if self.status in FINAL_STATUSES:  # scored: the stored result has the points
                self._result_html = self.manager.result_html(self.session_id)
            else:  # running: from the answers in memory, no database round trip
                if self._labels is None:
                    self._labels = catalog.item_labels(self.task_yaml, self.language)
                self._result_html = self.manager.render_result(
                    None, answer_items(self._answers, self._labels, {}),
                    {"state": "in_progress", "missing": []},
                )
        return self._result_html

    def publish(self) -> None:
        """Push the state to every watching console (at most every ``PUBLISH_INTERVAL_S``)."""
        if self._publish_pending:
            return
        self._publish_pending = True
        asyncio.get_running_loop().call_later(PUBLISH_INTERVAL_S, self._start_broadcast)

    def _start_broadcast(self) -> None:
        self._broadcasting = asyncio.ensure_future(self._broadcast())

    async def _broadcast(self) -> None:
        self._publish_pending = False
        if not self._watchers:
            return
        message = {"type": "state", "state": self.snapshot()}
        for websocket in list(self._watchers):
            try:
                await websocket.send_json(message)
            except Exception:
                self._watchers.discard(websocket)

    # ------------------------------------------------------------ callbacks
    def _clock(self) -> str:
        seconds = time.monotonic() - self._started
        return f"{int(seconds // 60):02d}:{seconds % 60:05.2f}"

    def note(self, kind: str, text: str, *, internal: bool | None = None) -> None:
        """Add a line to the console's timeline: ``at`` the time since the session began,
        ``iso`` the wall-clock time (the page shows it in the browser's zone), ``internal``
        for the planner's and the protocol's lines, which the console hides by default."""
        self.timeline.append({
            "at": self._clock(), "iso": datetime.now(UTC).isoformat(), "kind": kind,
            "text": text, "internal": kind in INTERNAL_KINDS if internal is None else internal,
        })

    def _item_labels(self) -> dict[str, catalog.ItemLabel]:
        return catalog.item_labels(self.task_yaml, self.language)

    def _title(self, component: str) -> str:
        label = self._item_labels().get(component)
        return label.title if label else component

    def _answer_note(self, record: Mapping[str, Any]) -> str | None:
        """A judged answer in the clinician's words: the item's title, the option's text."""
        line = answer_line(record)
        if line is None:
            return None
        component = str(record.get("component", ""))
        title = self._title(component)
        verdict = line[line.index("  [") + 2:] if "  [" in line else ""
        value = record.get("value")
        if value is None:
            why = str(record.get("no_answer") or "").replace("_", " ")
            said = "no answer" + (f" ({'timed out' if why == 'timeout' else why})" if why else "")
        else:
            label = self._item_labels().get(component)
            shown = line.split("PATIENT: ", 1)[1] if "PATIENT: " in line else str(value)
            said = label.options.get(str(value), shown) if label else shown
            if verdict:
                said = said.removesuffix(verdict).rstrip()
        return f"{title}: {said}" + (f" {verdict}" if verdict else "")

    def journal_record(self, kind: str, payload: Mapping[str, Any]) -> None:
        """Commit one journal record to the database (the executor's records and ours)."""
        self._seq += 1
        self.store.add_journal(self.session_id, self._seq, kind, payload)

    def _on_answer(self, answer: TabletAnswer) -> None:
        # Group-committed by the writer thread; the executor gets the percept only once
        # it is committed (``answers_committed``), so the next command acknowledges it.
        self._result_html = None
        try:
            future = self.store.queue_answer(
                self.session_id,
                component=answer.component,
                act=answer.act,
                value=answer.value,
                attempt=answer.attempt,
                modality=answer.channel,
            )
        except Exception:
            # The executor still gets the answer (and journals it): the session goes on.
            self._answer_not_stored()
        else:
            self._pending_answers.append((future, answer))
        self._answers.append(
            AnswerView(answer.component, answer.act, answer.value, answer.attempt,
                       answer.channel, utcnow())
        )

    def _answer_not_stored(self) -> None:
        log.exception("session %s: an answer could not be stored", self.session_id)
        self.alerts.append("an answer could not be stored in the database; see the journal")

    async def answers_committed(self) -> None:
        """Wait (off the event loop's back) until every answer received is committed."""
        while self._pending_answers:
            future, answer = self._pending_answers[0]
            try:
                if future.done():  # committed already (SQLite commits in place)
                    future.result()
                else:
                    await asyncio.wrap_future(future)
            except Exception as error:  # the writer could not store it: try once more here
                log.error("answer of session %s not group-committed (%s); storing it directly",
                          self.session_id, type(error).__name__)
                try:
                    self.store.add_answer(
                        self.session_id, component=answer.component, act=answer.act,
                        value=answer.value, attempt=answer.attempt, modality=answer.channel,
                    )
                except Exception:
                    self._answer_not_stored()
            if self._pending_answers and self._pending_answers[0][0] is future:
                self._pending_answers.popleft()

    def _on_command(self, command: Command) -> None:
        self.commands_sent += 1
        if isinstance(command, Say):
            if command.component_id:
                self.component = command.component_id
            if command.act_id:
                self.act = command.act_id
            self.text = command.text
            self.note("command", f"say: {command.text}")
        elif isinstance(command, Listen):
            self.note("command", f"listen {command.timeout_s:g}s for {command.act_id}",
                      internal=True)
        elif isinstance(command, ShowOptions):
            self.note("command", "options: " + " | ".join(o.text for o in command.options))
        elif isinstance(command, RunBehavior):
            self.note("command", f"behaviour {command.name}", internal=True)
            if command.name == "call_supervisor":
                self.alerts.append("the session asks for the clinician")
                self.note("alert", "the session asks for the clinician")
        elif isinstance(command, CallSupervisor):
            self.alerts.append(command.message or command.reason)
            self.note("alert", f"supervisor called: {command.message or command.reason}")
        else:
            self.note("command", command.kind, internal=True)
        self.publish()

    def _on_tablet_event(self, percept: Percept) -> None:
        if isinstance(percept, DoctorRequested):
            self.alerts.append("the patient pressed \"I need help\"")
        self.note("alert", f"patient pressed: {percept.kind}")

    def on_journal(self, record: Mapping[str, Any]) -> None:
        """One executor journal record: commit it, and update the live view."""
        kind = str(record.get("type", "record"))
        self.journal_record(kind, record)
        if kind == "plan":
            self._plan_stale = True
            if not record.get("initial"):
                self.replans.append(
                    {"at": self._clock(), "cause": str(record.get("cause", "")),
                     "plan_length": record.get("length")}
                )
        elif kind == "action":
            self.actions += 1
            self._plan_stale = True
            self.note("action", str(record.get("step", "")))
        elif kind == "safe_stop":
            self.alerts.append(str(record.get("reason", "")))
        elif kind in ("interrupt", "hold", "held"):
            self._on_hold_record(kind, record)
        if kind == "answer":
            said = self._answer_note(record)
            if said is not None:
                self.note("answer", said)
        elif kind != "action":
            # The same wording as the command line's live view (hriplan.execution.view).
            for line in describe(record, speech=False):
                self.note(line.kind, line.text.strip())
        self.publish()

    def _on_hold_record(self, kind: str, record: Mapping[str, Any]) -> None:
        """An event cut an act short (``interrupt``) or the robot waits (``hold``): alert
        the console; the status is *paused* while the robot holds, never *running*."""
        alert = str(record.get("alert") or "")
        if kind != "held" and alert:
            self.alerts.append(alert)
            self.note("alert", alert)
        if kind == "hold" and self.status == "running":
            self.status = "paused"
            self.store.set_status(self.session_id, "paused")
        elif kind == "held" and self.status == "paused" and not self.control.paused:
            self.status = "running"
            self.store.set_status(self.session_id, "running")

    def _refresh_plan(self) -> None:
        """The plan ahead as the dialogue it will produce (raw steps if it cannot be told)."""
        core = self.core
        if core is None:
            return
        steps = list(core.plan[core.position : core.position + PLAN_AHEAD_SHOWN])
        if self.compiled is not None:
            try:
                turns = catalog.dialogue_lines(self.compiled.explain(steps, self.language))
            except Exception:  # a view must never break the session
                turns = ()
            if turns:
                self.plan_ahead = [
                    f"{t['speaker']}: {t['text']}" if t["speaker"] else t["text"] for t in turns
                ]
                return
        self.plan_ahead = [str(step) for step in steps]

    # ------------------------------------------------------------- running
    async def _drive(self) -> None:
        try:
            outcome = await runner.run_session(self)
        except asyncio.CancelledError:
            raise
        except Exception as error:  # a bug must end the session visibly, not hang it
            log.exception("session %s failed", self.session_id)
            await self._finish("failed", f"internal error: {type(error).__name__}", result=None)
            return
        status = "stopped" if self.control.stopped else outcome.status
        reason = self.control.stop_reason if self.control.stopped else outcome.reason
        await self._finish(status, self._real_reason(status, reason, outcome.result),
                           result=outcome.result)

    def _real_reason(
        self, status: str, reason: str | None, result: Mapping[str, Any] | None
    ) -> str | None:
        """The executor says "goal reached" when the plan's goal holds, also when it was
        reached by calling the supervisor or with items unanswered: say what happened."""
        if reason != "goal reached":
            return reason
        missing = list((result or {}).get("missing") or ())
        if status == "supervisor":
            head = "the supervisor was called"
            if self.alerts:
                head += f" ({self.alerts[-1]})"
            return head + (f"; {len(missing)} item(s) unanswered" if missing else "")
        if missing:
            return f"ended with {len(missing)} item(s) unanswered"
        return "every item answered"

    async def _finish(
        self, status: str, reason: str | None, *, result: Mapping[str, Any] | None
    ) -> None:
        # Every journal record reaches the database before the session is final.
        await asyncio.to_thread(self.store.flush_journal)
        if result is None:
            # Stopped, failed or interrupted before a score: the database still says what
            # the session is (incomplete) and holds the partial total of what was answered.
            result = self.manager.partial_result(self.session_id, status, reason)
        self.store.set_result(self.session_id, result)
        self.status = status
        self.end_reason = reason
        self.store.set_status(self.session_id, status, end_reason=reason)
        self._result_html = None
        self.note("status", f"session {status}" + (f": {reason}" if reason else ""))
        await self.backend.notify({"type": "ended", "status": status})
        await self.backend.close()
        self.manager.retire(self)
        await self._broadcast()
        # What this session showed about the patient's interaction, into their profile
        # (after the consoles were told the session ended: they need not wait for it).
        await asyncio.to_thread(adapt.learn_quietly, self.manager, self.session_id)


class SessionManager:
    """The live sessions of this server process, by id and by pairing code."""

    def __init__(self, store: Store, config: WebConfig) -> None:
        self.store = store
        self.config = config
        self._live: dict[str, LiveSession] = {}
        self._closing: set[asyncio.Future[None]] = set()
        self.prepared_cache: dict[str, Any] = {}
        self.metrics = ServerMetrics()
        self._result_env = Environment(autoescape=True)
        self._result_template = self._result_env.from_string(
            (TEMPLATE_DIR / "result_block.html").read_text(encoding="utf-8")
        )

    def create(
        self,
        *,
        patient_id: int,
        clinician_id: int | None,
        task_name: str,
        task_yaml: str,
        language: str,
        adaptation: SessionAdaptation | None = None,
    ) -> LiveSession:
        """A new live session; ``adaptation`` (``adapt.for_new_session``) is stored with it."""
        code = self._unused_code()
        session_id = self.store.create_session(
            patient_id=patient_id,
            clinician_id=clinician_id,
            task_name=task_name,
            task_yaml=task_yaml,
            language=language,
            pairing_code_hash=auth.token_digest(code),
            pairing_expires_at=utcnow() + timedelta(seconds=self.config.pairing_code_ttl_s),
            adaptation=None if adaptation is None else adaptation.record(),
        )
        live = LiveSession(
            self,
            session_id=session_id,
            task_name=task_name,
            task_yaml=task_yaml,
            language=language,
            pairing_code=code,
            adaptation=adaptation,
        )
        self._live[session_id] = live
        return live

    async def resume_interrupted(self, session_id: str) -> LiveSession:
        """An interrupted session becomes live again, the same row and journal: its state is
        restored from the journal (``ResumeError`` naming the cause if it cannot be), and it
        waits, with a new pairing code, for its tablet and the clinician's start."""
        if session_id in self._live:
            raise SessionControlError("the session is live already: there is nothing to resume")
        row = self.store.session_row(session_id)
        if row is None:
            raise SessionControlError(f"no session {session_id!r}")
        if row.status != "interrupted":
            raise SessionControlError(
                f"the session is {row.status}: only an interrupted session can be resumed"
            )
        # Re-running the journal plans (CPU): off the event loop.
        resumption = await asyncio.to_thread(runner.restore_interrupted, self.config, row)
        code = self._unused_code()
        expires = utcnow() + timedelta(seconds=self.config.pairing_code_ttl_s)
        if session_id in self._live or not self.store.reopen_interrupted(
            session_id, auth.token_digest(code), expires
        ):
            raise SessionControlError("the session was resumed or closed meanwhile")
        live = LiveSession(
            self,
            session_id=session_id,
            task_name=row.task_name,
            task_yaml=row.task_yaml,
            language=row.language,
            pairing_code=code,
            resumption=resumption,
        )
        self._live[session_id] = live
        return live

    async def close_interrupted(self, session_id: str, by: str) -> dict[str, Any]:
        """Close an interrupted session as incomplete: its partial score (the executor's, from
        the journal; else the stored answers' points), the band only provisional."""
        row = self.store.session_row(session_id)
        if row is None:
            raise SessionControlError(f"no session {session_id!r}")
        if row.status != "interrupted" or session_id in self._live:
            raise SessionControlError(
                f"the session is {row.status}: only an interrupted session can be closed"
            )
        reason = f"closed as incomplete by {by} after an interruption"
        result = await asyncio.to_thread(runner.closed_result, self.config, row, reason)
        if result is None:
            result = self.partial_result(session_id, "closed", reason)
        if not self.store.close_interrupted(session_id, result, reason):
            raise SessionControlError("the session was resumed or closed meanwhile")
        return result

    def _unused_code(self) -> str:
        while True:
            code = auth.new_pairing_code()
            if self.store.session_for_pairing_code(auth.token_digest(code)) is None:
                return code

    def get(self, session_id: str) -> LiveSession | None:
        return self._live.get(session_id)

    def pair(self, code: str) -> LiveSession | None:
        """Consume a pairing code; the session's new tablet token is on the result."""
        digest = auth.token_digest(code)
        session_id = self.store.session_for_pairing_code(digest)
        live = self._live.get(session_id) if session_id else None
        if live is None or session_id is None:
            return None
        token = auth.new_token()
        if not self.store.pair(session_id, digest, auth.token_digest(token)):
            return None
        live.pairing_code = None
        live.tablet_token = token
        live.note("tablet", "tablet paired")
        live.publish()
        return live

    def renew_pairing(self, live: LiveSession) -> str:
        code = self._unused_code()
        self.store.renew_pairing(
            live.session_id,
            auth.token_digest(code),
            utcnow() + timedelta(seconds=self.config.pairing_code_ttl_s),
        )
        live.pairing_code = code
        live.tablet_token = None
        live.note("tablet", "new pairing code issued; the previous tablet is disconnected")
        closing = live.drop_tablet()
        if closing is not None:
            self._closing.add(closing)
            for task in [t for t in self._closing if t.done()]:
                self._closing.discard(task)
        live.publish()
        return code

    def alert_all(self, text: str) -> None:
        """Show an alert on the console of every live session (pairing lockouts)."""
        for live in self._live.values():
            live.alerts.append(text)
            live.note("alert", text)
            live.publish()

    def retire(self, live: LiveSession) -> None:
        self._live.pop(live.session_id, None)

    async def watch(self, session_id: str, websocket: WebSocket) -> None:
        live = self._live.get(session_id)
        if live is not None:
            await live.watch(websocket)
            return
        try:
            await websocket.send_json({"type": "state", "state": self.snapshot(session_id)})
            await websocket.close()
        except Exception:
            pass

    def snapshot(self, session_id: str) -> dict[str, Any]:
        live = self._live.get(session_id)
        if live is not None:
            return live.snapshot()
        view = self.store.session_view(session_id)
        journal = self.store.journal(session_id, kinds=["plan"])
        replans = [
            {"at": entry.at.strftime("%H:%M:%S"), "cause": entry.payload.get("cause", ""),
             "plan_length": entry.payload.get("length")}
            for entry in journal[1:]
        ]
        return {
            "session_id": session_id,
            "status": view.status if view else "unknown",
            "end_reason": view.end_reason if view else None,
            "pairing_code": None,
            "paired": False,
            "tablet_connected": False,
            "component": "",
            "act": "",
            "text": "",
            "actions": len(self.store.journal(session_id, kinds=["action"])),
            "replans": replans,
            "plan_ahead": [],
            "timeline": [],
            "alerts": [],
            "result_html": self.result_html(session_id),
            "completeness": self.completeness(session_id),
        }

    def result_items(self, session_id: str) -> list[dict[str, Any]]:
        """Per item: the last answer, its points, the attempts and the channel."""
        view = self.store.session_view(session_id)
        row = self.store.session_row(session_id)
        labels = catalog.item_labels(row.task_yaml, row.language) if row is not None else {}
        points: Mapping[str, Any] = {}
        if view is not None and view.result is not None:
            points = view.result.get("items", {}) or {}
        return answer_items(self.store.answers(session_id), labels, points)

    def partial_result(self, session_id: str, status: str, reason: str | None) -> dict[str, Any]:
        """A result for a session that ended without a score: incomplete, partial total."""
        items = self.result_items(session_id)
        points = [item["points"] for item in items if isinstance(item["points"], int | float)]
        return {
            "outcome": status,
            "reason": reason,
            "total": _number(sum(points)) if points else None,
            "max_total": None,
            "band": None,
            "provisional_band": None,
            "complete": False,
            "missing": self.missing_items(session_id),
            "items": {},
        }

    def missing_items(self, session_id: str) -> list[str]:
        """Component ids of the items with no usable answer (from the score if there is one)."""
        view = self.store.session_view(session_id)
        if view is not None and view.result is not None and view.result.get("missing") is not None:
            return [str(c) for c in view.result["missing"]]
        row = self.store.session_row(session_id)
        labels = catalog.item_labels(row.task_yaml, row.language) if row is not None else {}
        answered = {a.component for a in self.store.answers(session_id) if a.value is not None}
        return [cid for cid, label in labels.items() if label.asks and cid not in answered]

    def completeness(self, session_id: str) -> dict[str, Any]:
        """What every page says about the result: in progress, complete, or incomplete
        with the missing items named (a partial total, no final band)."""
        view = self.store.session_view(session_id)
        if view is None:
            return {"state": "unknown", "missing": []}
        if view.status in LIVE_STATUSES:
            return {"state": "in_progress", "missing": []}
        result = view.result or {}
        if result.get("complete") is True and view.status in ("finished", "supervisor"):
            return {"state": "complete", "missing": []}
        row = self.store.session_row(session_id)
        labels = catalog.item_labels(row.task_yaml, row.language) if row is not None else {}
        missing = [
            labels[cid].title if cid in labels else cid for cid in self.missing_items(session_id)
        ]
        return {"state": "incomplete", "missing": missing}

    def result_html(self, session_id: str) -> str:
        view = self.store.session_view(session_id)
        return self.render_result(
            view.result if view else None, self.result_items(session_id),
            self.completeness(session_id),
        )

    def render_result(
        self,
        result: Mapping[str, Any] | None,
        items: list[dict[str, Any]],
        completeness: Mapping[str, Any],
    ) -> str:
        return self._result_template.render(result=result, items=items, completeness=completeness)

    async def shutdown(self) -> None:
        """Server stopping: live sessions end as interrupted, answers already stored."""
        for live in list(self._live.values()):
            await live.interrupt("the server was shut down")


def answer_items(
    answers: list[AnswerView],
    labels: Mapping[str, catalog.ItemLabel],
    points: Mapping[str, Any],
) -> list[dict[str, Any]]:
    """Per item: the last answer, its points, the attempts and the channel."""
    items: dict[str, dict[str, Any]] = {}
    for answer in answers:
        label = labels.get(answer.component)
        item = items.setdefault(
            answer.component,
            {"component": label.title if label else answer.component, "value": None,
             "attempts": 0, "modality": "", "points": points.get(answer.component)},
        )
        item["attempts"] = max(item["attempts"], answer.attempt)
        if answer.value is not None:
            item["value"] = label.options.get(answer.value, answer.value) if label else (
                answer.value
            )
            item["modality"] = answer.modality
            if answer.component not in points and label and answer.value in label.points:
                # Before (or without) a score: the points the task file gives the option.
                item["points"] = _number(label.points[answer.value])
    return list(items.values())


class _Heartbeat:
    """Pings a WebSocket every ``interval_s``; a tablet silent for three intervals is
    closed (4408), so the console shows it gone and the page reconnects."""

    def __init__(
        self, websocket: WebSocket, interval_s: float, *, close_when_silent: bool = True
    ) -> None:
        self.websocket = websocket
        self.interval_s = interval_s
        self.close_when_silent = close_when_silent
        self._loop = asyncio.get_running_loop()
        self._last_seen = self._loop.time()
        self._task = asyncio.create_task(self._run(), name="heartbeat")

    def seen(self) -> None:
        self._last_seen = self._loop.time()

    def stop(self) -> None:
        self._task.cancel()

    async def _run(self) -> None:
        while True:
            await asyncio.sleep(self.interval_s)
            silent = self._loop.time() - self._last_seen
            if self.close_when_silent and silent > 3 * self.interval_s:
                log.info("a tablet was silent for %.0f s; closing its connection", silent)
                with contextlib.suppress(Exception):
                    await self.websocket.close(code=4408)
                return
            if not await _send_quietly(self.websocket, {"type": "ping"}):
                return


async def _send_quietly(websocket: WebSocket, message: Mapping[str, Any]) -> bool:
    """Send ``message``; ``False`` if the socket is gone (its reader will notice)."""
    try:
        await websocket.send_json(dict(message))
    except Exception:
        return False
    return True


#: Timeline kinds the console shows only with "show planner details" on.
INTERNAL_KINDS = frozenset({"action", "percept", "replan", "plan"})


def _describe_percept(percept: Percept) -> str:
    data = percept.to_dict()
    data.pop("type", None)
    details = ", ".join(f"{k}={v}" for k, v in data.items() if v not in (None, "", ()))
    return percept.kind + (f" ({details})" if details else "")


def _number(value: float) -> float | int:
    return int(value) if float(value).is_integer() else value
