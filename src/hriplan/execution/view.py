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
    "battery_ok": "battery charged",
    "stop": "stop pressed",
    "pause": "paused by the clinician",
    "resume": "resumed",
    "skip": "skip requested",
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
        line = answer_line(record)
        return [] if line is None else [ViewLine("answer", line)]
    if kind == "percepts":
        return [shown for item in _mappings(record.get("items")) if (shown := percept_line(item))]
    if kind == "plan" and not record.get("initial"):
        length = record.get("length")
        ms = _seconds(record.get("planning_s")) * 1000.0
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
        ms = _seconds(record.get("planning_s")) * 1000
        how = record.get("method", "search")
        return [ViewLine("replan", f"plan: {record.get('length')} steps ({how}, {ms:.1f} ms)")]
    if kind == "safe_stop":
        return [ViewLine("stop", f"SAFE STOP: {record.get('reason')}")]
    if kind == "resume":
        return [ViewLine("event", f"↺ resumed: {record.get('answers_kept')} answer(s) kept, "
                                  "the open question is asked again")]  # fmt: skip
    return []


# Get Up & Go stages (and other detections) as a sentence reads them.
STAGE_NAMES: Mapping[str, str] = {
    "near_chair": "next to the chair",
    "seated_again": "seated again",
    "go": "start",
    "reached_line": "at the line",
    "back": "back at the chair",
}


def percept_line(item: Mapping[str, Any]) -> ViewLine | None:
    """A percept as a person reads it, or None for those the answer record already shows
    (answers, timeouts) and for plain completions. The journal keeps the raw values."""
    ptype = str(item.get("type"))
    if ptype == "stage":
        return ViewLine("answer", f"  PATIENT: {stage_text(item)}")
    if ptype == "pose":
        return ViewLine("answer", f"  PATIENT: {pose_percept_text(item)}")
    if ptype == "failed":
        reason = item.get("reason")
        because = f": {reason}" if reason else ""
        return ViewLine("event", f"  ! the robot could not do it{because}")
    if ptype == "robot_fault":
        message = item.get("message") or "no details"
        fatal = "" if item.get("recoverable", True) is not False else " (it cannot go on)"
        return ViewLine("event", f"  ! robot fault: {message}{fatal}")
    if ptype == "battery_low":
        level = item.get("level")
        shown = f" ({_number(level) * 100:.0f} %)" if _is_number(level) else ""
        return ViewLine("event", f"  ! battery low{shown}")
    if ptype == "unknown":
        what = item.get("type_name")
        return ViewLine("event", f"  ! unknown percept {what!r} (ignored)" if what else
                        f"  ! {EVENT_NAMES['unknown']}")  # fmt: skip
    name = EVENT_NAMES.get(ptype)
    if name is not None and item.get("command_id") is None:
        return ViewLine("event", f"  ! {name}")
    return None


def stage_text(item: Mapping[str, Any]) -> str:
    """``seated detected after 3.9 s``; ``at the line detected after 9.2 s, walked 3.0 m``."""
    stage = str(item.get("stage") or "stage")
    label = STAGE_NAMES.get(stage, stage.replace("_", " "))
    elapsed = item.get("elapsed_s")
    after = f"after {_number(elapsed):.1f} s" if _is_number(elapsed) and elapsed else ""
    distance = item.get("distance_m")
    walked = f", walked {_number(distance):.1f} m" if _is_number(distance) else ""
    return f"{label} detected" + (f" {after}" if after else "") + walked


def pose_percept_text(item: Mapping[str, Any]) -> str:
    """``pose arms_up right, held 3.2 s``; ``pose arms_up: left arm wrong``."""
    pose = str(item.get("pose") or "").replace("_", " ")
    name = f"pose {pose}" if pose else "pose"
    held = item.get("hold_s")
    held_text = f"held {_number(held):.1f} s" if _is_number(held) else ""
    if item.get("correct") is True:
        return f"{name} right" + (f", {held_text}" if held_text else "")
    wrong = item.get("wrong_arms")
    arms = [str(arm) for arm in wrong] if isinstance(wrong, list) else []
    if arms:
        return f"{name}: {' and '.join(arms)} arm{'s' if len(arms) > 1 else ''} wrong"
    return f"{name} not held long enough" + (f" ({held_text})" if held_text else "")


def answer_line(record: Mapping[str, Any]) -> str | None:
    """The patient's answer as judged. A sensor's answer (a detection, a pose) repeats the
    percept line before it, so it is shown only when its verdict adds something."""
    value = record.get("value")
    act = record.get("act")
    verdict = []
    if record.get("plausible") is False:
        verdict.append("not plausible")
    elif record.get("correct") is False:
        verdict.append("not correct")
    attempt = record.get("attempt", 1)
    if _is_number(attempt) and attempt > 1:
        verdict.append(f"attempt {attempt:g}")
    suffix = f"  [{', '.join(verdict)}]" if verdict else ""
    if value is None:
        why = record.get("no_answer")
        reason = {"timeout": "timed out"}.get(str(why), str(why).replace("_", " ")) if why else ""
        return f"  (no answer to {act}{': ' + reason if reason else ''}){suffix}"
    if record.get("channel") == "sensor" and isinstance(value, Mapping):
        return f"  → {_short(answer_text(value, record))}{suffix}" if verdict else None
    return f"  PATIENT: {_short(answer_text(value, record))}{suffix}"


def answer_text(value: Any, record: Mapping[str, Any] | None = None) -> str:
    """A judged answer value in words, for every answer kind: options and yes/no (an id),
    numbers, months and weekdays (an index the judge also spelt out in ``detail``), words
    (a list), detections and poses (a dict)."""
    record = record or {}
    if isinstance(value, bool):
        return "yes" if value else "no"
    if _is_number(value):
        shown = str(record.get("detail") or "").split(";")[0].split(" vs ")[0].strip()
        if shown.isalpha():  # a month or weekday index: the judge wrote its name
            return shown
        return f"{_number(value):g}"
    if isinstance(value, str):
        text = value.replace("_", " ")
        raw = record.get("raw")
        if isinstance(raw, str) and raw.strip() and _plain(raw) not in {_plain(value), ""}:
            return f"{text} (said: {raw.strip()!r})"
        return text
    if isinstance(value, list):
        return ", ".join(str(item) for item in value) if value else "none of the words"
    if isinstance(value, Mapping):
        if {"left_ok", "right_ok"} & value.keys():
            return _pose_value_text(value)
        if {"detected", "done", "accepted", "seconds", "steps"} & value.keys():
            return _detection_value_text(value)
        return ", ".join(f"{str(key).replace('_', ' ')} {item}" for key, item in value.items())
    return str(value)


def _detection_value_text(value: Mapping[str, Any]) -> str:
    detected = value.get("detected", value.get("done", value.get("accepted", True)))
    if not detected:
        return "not detected"
    if value.get("overshoot"):
        distance = value.get("distance_m")
        far = f" ({_number(distance):.1f} m)" if _is_number(distance) else ""
        return f"went further than asked{far}"
    steps = value.get("steps")
    if _is_number(steps):
        return f"{_number(steps):g} steps done"
    parts = ["detected"]
    seconds = value.get("seconds")
    if _is_number(seconds) and seconds:
        parts.append(f"after {_number(seconds):.1f} s")
    distance = value.get("distance_m")
    if _is_number(distance):
        parts.append(f"at {_number(distance):.1f} m")
    return " ".join(parts)


def _pose_value_text(value: Mapping[str, Any]) -> str:
    held = value.get("held_s")
    held_text = f", held {_number(held):.1f} s" if _is_number(held) and _number(held) > 0 else ""
    wrong = value.get("wrong_arm")
    if wrong:
        arms = "both arms" if wrong == "both" else f"{wrong} arm"
        return f"pose wrong: {arms}{held_text}"
    if value.get("left_ok") is False or value.get("right_ok") is False:
        return f"pose wrong{held_text}"
    return f"pose right{held_text}"


def _mappings(value: Any) -> list[Mapping[str, Any]]:
    """The mappings in a list field of a record (a view shows what it can of an odd one)."""
    return [item for item in value if isinstance(item, Mapping)] if isinstance(value, list) else []


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and value == value


def _number(value: Any) -> float:
    return float(value)


def _seconds(value: Any) -> float:
    return float(value) if _is_number(value) else 0.0


def _plain(text: str) -> str:
    return " ".join(text.lower().replace("_", " ").split())


def _action_lines(record: Mapping[str, Any], speech: bool) -> list[ViewLine]:
    lines: list[ViewLine] = []
    for command in _mappings(record.get("commands")):
        ctype = command.get("type")
        if ctype == "say" and speech:
            where = command.get("component_id") or "system"
            lines.append(ViewLine("say", f"[{where}] ROBOT: {command.get('text')}"))
        elif ctype == "show_options" and speech:
            options = " · ".join(str(o.get("text")) for o in _mappings(command.get("options")))
            lines.append(ViewLine("listen", f"  options: {options}"))
        elif ctype == "run_behavior" and speech:
            lines.append(ViewLine("behavior", f"  [behaviour {command.get('name')}]"))
        elif ctype == "call_supervisor" and speech:
            lines.append(ViewLine("supervisor", f"  [supervisor called: {command.get('reason')}]"))
    return lines


def _short(value: Any) -> str:
    text = str(value)
    return text if len(text) <= 80 else text[:77] + "..."
