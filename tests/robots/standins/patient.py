"""A scripted patient shared by the robot stand-in processes (ROS 2, NAOqi).

It turns each command (as its JSON dict) into the percepts a real robot would
report (as JSON dicts, events first, the terminal percept last), from a fixed
answer script, so a test knows the score the session must produce.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class ScriptedPatient:
    """``answers`` maps act id → option value (default: the act's first option);
    ``lose_at_listen`` makes the patient walk away at that (1-based) answer
    request and come back when called; ``wrong_poses`` lists poses performed
    wrongly (left arm) the first time they are asked for."""

    answers: Mapping[str, str] = field(default_factory=dict)
    lose_at_listen: int | None = None
    wrong_poses: frozenset[str] = frozenset()
    log_path: Path | None = None
    present: bool = True
    listens: int = 0
    given: dict[str, str] = field(default_factory=dict)
    _pose_attempts: dict[str, int] = field(default_factory=dict)

    def log(self, record: dict[str, Any]) -> None:
        if self.log_path is None:
            return
        record = {"t_ns": time.monotonic_ns(), **record}
        with self.log_path.open("a", encoding="utf-8") as handle:
            handle.write(json.dumps(record) + "\n")

    def on_command(self, command: Mapping[str, Any]) -> list[dict[str, Any]]:
        kind = command.get("type")
        cid = command.get("id")
        if kind == "listen":
            return self._listen(command)
        if kind == "run_behavior":
            if command.get("name") == "call_patient" and not self.present:
                self.present = True
                return [{"type": "person_detected"}, {"type": "done", "command_id": cid}]
            return [{"type": "done", "command_id": cid}]
        if kind in {"say", "show_options", "clear_screen", "call_supervisor"}:
            return [{"type": "done", "command_id": cid}]
        return [{"type": "failed", "command_id": cid, "reason": f"unknown command {kind}"}]

    def _listen(self, command: Mapping[str, Any]) -> list[dict[str, Any]]:
        cid = command.get("id")
        self.listens += 1
        events: list[dict[str, Any]] = []
        if self.lose_at_listen is not None and self.listens == self.lose_at_listen:
            self.present = False
            events.append({"type": "person_lost"})
        if not self.present:
            return [*events, {"type": "no_answer", "command_id": cid, "reason": "nobody there"}]
        expect = command.get("expect", "answer")
        act = str(command.get("act_id", ""))
        if expect == "confirmation":
            return [*events, {"type": "answer", "command_id": cid, "value": "yes", "raw": "yes"}]
        if expect == "pose":
            pose = str(command.get("target", ""))
            attempt = self._pose_attempts.get(pose, 0) + 1
            self._pose_attempts[pose] = attempt
            if pose in self.wrong_poses and attempt == 1:
                return [
                    *events,
                    {
                        "type": "pose",
                        "command_id": cid,
                        "pose": pose,
                        "correct": False,
                        "wrong_arms": ["left"],
                    },
                ]
            return [
                *events,
                {"type": "pose", "command_id": cid, "pose": pose, "correct": True, "hold_s": 5.0},
            ]
        if expect == "stage":
            stage = str(command.get("target", ""))
            return [*events, {"type": "stage", "command_id": cid, "stage": stage, "elapsed_s": 2.0}]
        options = [str(o["value"]) for o in command.get("options", [])]
        value = self.answers.get(act) or (options[0] if options else "yes")
        self.given[act] = value
        self.log({"answer": act, "value": value})
        return [
            *events,
            {
                "type": "answer",
                "command_id": cid,
                "value": value,
                "raw": value,
                "channel": "speech",
            },
        ]
