"""Views of a session: pure functions from journal records to lines of text.

The CLI's live display, a replay listing and any other front end reuse these,
so a session reads the same everywhere.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

EVENT_NAMES: Mapping[str, str] = {
    "person_lost": "patient left",
    "person_detected": "patient back",
    "battery_low": "battery low",
    "stop": "stop pressed",
    "doctor_requested": "help requested",
    "response_change": "answer change requested",
    "robot_fault": "robot fault",
    "unknown": "unknown percept (ignored)",
}


@dataclass(frozen=True, slots=True)
class ViewLine:
    """One line of a session view; ``kind`` picks its style."""

    kind: str  # say | listen | behavior | supervisor | answer | event | replan | stop | end
    text: str


def describe(record: Mapping[str, Any], *, speech: bool = True) -> list[ViewLine]:
    """The lines a journal record shows (``speech=False`` hides what the robot says and
    does, for back ends that show it themselves, like the console)."""
    kind = record.get("type")
    if kind == "action":
        return _action_lines(record, speech)
    if kind == "answer":
        value = record.get("value")
        if value is None:
            return [ViewLine("answer", f"  (no answer to {record.get('act')})")]
        verdict = []
        if record.get("plausible") is False:
            verdict.append("not plausible")
        elif record.get("correct") is False:
            verdict.append("not correct")
        attempt = record.get("attempt", 1)
        if attempt and attempt > 1:
            verdict.append(f"attempt {attempt}")
        suffix = f"  [{', '.join(verdict)}]" if verdict else ""
        return [ViewLine("answer", f"  PATIENT: {_short(value)}{suffix}")]
    if kind == "percepts":
        lines = []
        for item in record.get("items", ()):
            name = EVENT_NAMES.get(str(item.get("type")))
            if name is not None and item.get("command_id") is None:
                lines.append(ViewLine("event", f"  ! {name}"))
        return lines
    if kind == "plan" and not record.get("initial"):
        length = record.get("length")
        ms = float(record.get("planning_s") or 0.0) * 1000.0
        how = record.get("method", "search")
        if length is None:
            return [ViewLine("stop", f"  ↻ replanning failed ({record.get('status')}): "
                                     f"{record.get('cause')}")]  # fmt: skip
        return [
            ViewLine(
                "replan",
                f"  ↻ replan ({how}, {ms:.1f} ms, {length} steps ahead): {record.get('cause')}",
            )
        ]
    if kind == "plan":
        ms = float(record.get("planning_s") or 0) * 1000
        how = record.get("method", "search")
        return [ViewLine("replan", f"plan: {record.get('length')} steps ({how}, {ms:.1f} ms)")]
    if kind == "safe_stop":
        return [ViewLine("stop", f"SAFE STOP: {record.get('reason')}")]
    return []


def _action_lines(record: Mapping[str, Any], speech: bool) -> list[ViewLine]:
    lines: list[ViewLine] = []
    for command in record.get("commands", ()):
        ctype = command.get("type")
        if ctype == "say" and speech:
            where = command.get("component_id") or "system"
            lines.append(ViewLine("say", f"[{where}] ROBOT: {command.get('text')}"))
        elif ctype == "show_options" and speech:
            options = " · ".join(str(o.get("text")) for o in command.get("options", ()))
            lines.append(ViewLine("listen", f"  options: {options}"))
        elif ctype == "run_behavior" and speech:
            lines.append(ViewLine("behavior", f"  [behaviour {command.get('name')}]"))
        elif ctype == "call_supervisor" and speech:
            lines.append(ViewLine("supervisor", f"  [supervisor called: {command.get('reason')}]"))
    return lines


def _short(value: Any) -> str:
    text = str(value)
    return text if len(text) <= 80 else text[:77] + "..."
