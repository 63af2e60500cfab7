"""The tablet back end checks what the page sends and records answers at once."""

from __future__ import annotations

import asyncio
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import pytest

from hriplan.robots.base import (
    AnswerGiven,
    DoctorRequested,
    Done,
    Failed,
    Listen,
    NoAnswer,
    Option,
    PersonLost,
    Say,
    SessionInfo,
    ShowOptions,
)
from hriplan.web.tablet import TabletAnswer, TabletBackend


class FakePage:
    def __init__(self) -> None:
        self.sent: list[dict[str, Any]] = []

    async def send_json(self, data: Any, mode: str = "text") -> None:
        self.sent.append(data)


def _run(coro: Any) -> Any:
    # In a thread of its own: Playwright's sync API keeps an event loop in the main thread.
    with ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(asyncio.run, coro).result()


def test_commands_reach_the_page_and_answers_are_recorded_first() -> None:
    async def scenario() -> tuple[list[TabletAnswer], list[Any], FakePage]:
        answers: list[TabletAnswer] = []
        backend = TabletBackend(on_answer=answers.append)
        page = FakePage()
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        await backend.attach(page)
        await backend.send(Say(id=1, text="Can you eat alone?", act_id="q", component_id="feeding"))
        options = (Option("independent", "Yes, alone"), Option("unable", "No"))
        await backend.send(ShowOptions(id=2, options=options, act_id="q"))
        await backend.send(Listen(id=3, act_id="q", options=options, timeout_s=5))
        assert backend.receive_from_page({"type": "done", "command_id": 1}) is not None
        assert backend.receive_from_page({"type": "done", "command_id": 2}) is not None
        given = backend.receive_from_page(
            {"type": "answer", "command_id": 3, "value": "independent", "channel": "speech"}
        )
        assert isinstance(given, AnswerGiven) and given.channel == "touch"
        # The answer was recorded before the executor read it.
        assert len(answers) == 1
        received = [await backend.receive() for _ in range(3)]
        await backend.close()
        return answers, received, page

    answers, received, page = _run(scenario())
    assert [m["type"] for m in page.sent] == ["restore", "say", "show_options", "listen"]
    assert answers == [TabletAnswer("feeding", "q", "independent", "", 1, "touch")]
    assert [type(p) for p in received] == [Done, Done, AnswerGiven]


def test_page_cannot_end_unknown_commands_or_raise_robot_events() -> None:
    async def scenario() -> list[Any]:
        backend = TabletBackend()
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        await backend.send(Say(id=1, text="hello"))
        results = [
            backend.receive_from_page({"type": "answer", "command_id": 1, "value": "x"}),
            backend.receive_from_page({"type": "done", "command_id": 99}),
            backend.receive_from_page({"type": "person_lost"}),
            backend.receive_from_page({"type": "battery_low"}),
            backend.receive_from_page({"type": "made_up"}),
            backend.receive_from_page(["not", "an", "object"]),
        ]
        assert all(result is None for result in results)
        help_request = backend.receive_from_page({"type": "doctor_requested"})
        assert isinstance(help_request, DoctorRequested)
        done = backend.receive_from_page({"type": "done", "command_id": 1})
        assert isinstance(done, Done)
        # A second terminal percept for the same command is ignored.
        assert backend.receive_from_page({"type": "done", "command_id": 1}) is None
        return [await backend.receive(), await backend.receive()]

    assert [type(p) for p in _run(scenario())] == [DoctorRequested, Done]


def test_listen_ends_with_no_answer_when_the_page_is_gone() -> None:
    async def scenario() -> tuple[Any, list[TabletAnswer]]:
        answers: list[TabletAnswer] = []
        backend = TabletBackend(on_answer=answers.append, listen_timeout_s=0.05)
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        await backend.send(Listen(id=4, act_id="q", timeout_s=30))
        percept = await asyncio.wait_for(backend.receive(), timeout=5)
        return percept, answers

    percept, answers = _run(scenario())
    assert isinstance(percept, NoAnswer) and percept.command_id == 4
    assert answers[0].value is None and answers[0].attempt == 1


def test_reconnected_page_gets_the_open_commands() -> None:
    async def scenario() -> FakePage:
        backend = TabletBackend()
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        await backend.send(Say(id=1, text="Question?", act_id="q", component_id="c"))
        page = FakePage()
        await backend.attach(page)
        backend.inject(PersonLost())
        assert isinstance(await backend.receive(), PersonLost)
        return page

    page = _run(scenario())
    restore = page.sent[0]
    assert restore["type"] == "restore" and restore["text"] == "Question?"
    assert [c["id"] for c in restore["pending"]] == [1]


@pytest.mark.parametrize("attempts", [2])
def test_attempts_are_counted_per_act(attempts: int) -> None:
    async def scenario() -> list[TabletAnswer]:
        answers: list[TabletAnswer] = []
        backend = TabletBackend(on_answer=answers.append)
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        for attempt in range(attempts):
            await backend.send(Listen(id=10 + attempt, act_id="q"))
            backend.receive_from_page({"type": "no_answer", "command_id": 10 + attempt})
        return answers

    assert [a.attempt for a in _run(scenario())] == [1, 2]


def test_stopping_fails_every_open_command() -> None:
    async def scenario() -> list[Any]:
        backend = TabletBackend()
        await backend.connect(SessionInfo(session_id="s", task="barthel"))
        await backend.send(Say(id=1, text="hello"))
        await backend.send(Listen(id=2, act_id="q", timeout_s=30))
        backend.fail_open_commands("stopped by the clinician")
        received = [await backend.receive(), await backend.receive()]
        assert backend.open_commands == []
        # The page's late answer no longer ends anything.
        assert backend.receive_from_page({"type": "answer", "command_id": 2, "value": "x"}) is None
        return received

    received = _run(scenario())
    assert [(type(p), p.command_id) for p in received] == [(Failed, 1), (Failed, 2)]
