"""Judging an answer: is it plausible, is it correct, what value and how many points.

One implementation for the simulator, the console, the tablet page and the robots, so the
rules live with the task (its answer spec) and nowhere else. A *plausible* answer means
something for the question (one of the options, a year, a weekday); a *correct* one matches
the ground truth (today's date, the configured place, the target words, previous − 7).
"""

from __future__ import annotations

import datetime as dt
import re
import unicodedata
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hriplan.model.interaction import CommunicativeAct
from hriplan.model.taskfile import AnswerSpec, CorrectSpec, OptionSpec, PoseSpec


@dataclass(frozen=True, slots=True)
class AnswerContext:
    """What judging needs besides the answer: the date, the place, earlier answers."""

    today: dt.date = field(default_factory=dt.date.today)
    place: Mapping[str, str] = field(default_factory=dict)
    lang: str = "en"
    previous: Mapping[str, Any] = field(default_factory=dict)
    """Values of earlier answers by ``component.act`` id (serial subtraction)."""
    targets: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    """Target words of registration acts by ``component.act`` id (for recall)."""
    attempt: int = 1
    southern_hemisphere: bool = False


@dataclass(frozen=True, slots=True)
class Judgement:
    plausible: bool
    correct: bool
    value: Any
    points: float
    detail: str = ""


NO_ANSWER = Judgement(False, False, None, 0.0, "no answer")


def normalize(text: str) -> str:
    """Lower case, no accents, single spaces, no punctuation."""
    folded = unicodedata.normalize("NFKD", text.lower())
    plain = "".join(ch for ch in folded if not unicodedata.combining(ch))
    return " ".join(re.sub(r"[^a-z0-9ñ ]+", " ", plain).split())


_YES = {"yes", "y", "yeah", "yep", "sure", "of course", "true", "si", "claro", "vale", "s"}
_NO = {"no", "n", "nope", "not", "false", "nunca", "never"}

_MONTHS = {
    "en": "january february march april may june july august september october november december",
    "es": "enero febrero marzo abril mayo junio julio agosto septiembre octubre noviembre "
    "diciembre",
}
_WEEKDAYS = {
    "en": "monday tuesday wednesday thursday friday saturday sunday",
    "es": "lunes martes miercoles jueves viernes sabado domingo",
}
_SEASONS = {
    "spring": "spring",
    "summer": "summer",
    "autumn": "autumn",
    "fall": "autumn",
    "winter": "winter",
    "primavera": "spring",
    "verano": "summer",
    "otono": "autumn",
    "invierno": "winter",
}

_UNITS = {
    "zero": 0,
    "one": 1,
    "two": 2,
    "three": 3,
    "four": 4,
    "five": 5,
    "six": 6,
    "seven": 7,
    "eight": 8,
    "nine": 9,
    "ten": 10,
    "eleven": 11,
    "twelve": 12,
    "thirteen": 13,
    "fourteen": 14,
    "fifteen": 15,
    "sixteen": 16,
    "seventeen": 17,
    "eighteen": 18,
    "nineteen": 19,
    "twenty": 20,
    "thirty": 30,
    "forty": 40,
    "fifty": 50,
    "sixty": 60,
    "seventy": 70,
    "eighty": 80,
    "ninety": 90,
    "cero": 0,
    "uno": 1,
    "un": 1,
    "una": 1,
    "dos": 2,
    "tres": 3,
    "cuatro": 4,
    "cinco": 5,
    "seis": 6,
    "siete": 7,
    "ocho": 8,
    "nueve": 9,
    "diez": 10,
    "once": 11,
    "doce": 12,
    "trece": 13,
    "catorce": 14,
    "quince": 15,
    "dieciseis": 16,
    "diecisiete": 17,
    "dieciocho": 18,
    "diecinueve": 19,
    "veinte": 20,
    "veintiuno": 21,
    "veintidos": 22,
    "veintitres": 23,
    "veinticuatro": 24,
    "veinticinco": 25,
    "veintiseis": 26,
    "veintisiete": 27,
    "veintiocho": 28,
    "veintinueve": 29,
    "treinta": 30,
    "cuarenta": 40,
    "cincuenta": 50,
    "sesenta": 60,
    "setenta": 70,
    "ochenta": 80,
    "noventa": 90,
    "cien": 100,
    "ciento": 100,
    "doscientos": 200,
    "trescientos": 300,
    "cuatrocientos": 400,
    "quinientos": 500,
    "seiscientos": 600,
    "setecientos": 700,
    "ochocientos": 800,
    "novecientos": 900,
}
_SCALES = {"hundred": 100, "thousand": 1000, "mil": 1000}
_FILLERS = {"and", "y", "a", "el", "la", "the", "is", "es", "it", "its", "number"}


def parse_number(raw: Any) -> float | None:
    """A number from digits or English/Spanish number words (``ninety three``, ``dos mil``)."""
    if isinstance(raw, bool):
        return None
    if isinstance(raw, int | float):
        return float(raw)
    if not isinstance(raw, str):
        return None
    text = normalize(raw)
    digits = re.search(r"-?\d+(?:\.\d+)?", text)
    if digits:
        return float(digits.group())
    total = 0
    current = 0
    seen = False
    for word in text.split():
        if word in _FILLERS:
            continue
        if word in _UNITS:
            current += _UNITS[word]
            seen = True
        elif word == "hundred":
            current = max(current, 1) * 100
            seen = True
        elif word in _SCALES:
            total += max(current, 1) * _SCALES[word]
            current = 0
            seen = True
        else:
            return None
    return float(total + current) if seen else None


def _word_index(raw: Any, table: Mapping[str, str]) -> int | None:
    text = normalize(str(raw))
    for names in table.values():
        for index, name in enumerate(names.split()):
            if name in text.split() or text == name:
                return index
    return None


def season_of(day: dt.date, southern: bool = False) -> str:
    """Meteorological season of a date."""
    northern = ("winter", "spring", "summer", "autumn")[(day.month % 12) // 3]
    if not southern:
        return northern
    return {"winter": "summer", "summer": "winter", "spring": "autumn", "autumn": "spring"}[
        northern
    ]


def _localized_list(values: Mapping[str, list[str]] | list[str] | None, lang: str) -> list[str]:
    if values is None:
        return []
    if isinstance(values, list):
        return values
    return values.get(lang) or values.get("en") or next(iter(values.values()), [])


def target_words(answer: AnswerSpec | None, lang: str) -> tuple[str, ...]:
    """The words a registration act asks to repeat, in ``lang``."""
    if answer is None or answer.correct is None:
        return ()
    return tuple(normalize(w) for w in _localized_list(answer.correct.words, lang))


def _words_of(raw: Any) -> list[str]:
    if isinstance(raw, list | tuple):
        return [normalize(str(w)) for w in raw if str(w).strip()]
    return normalize(str(raw)).split()


def _expected(
    correct: CorrectSpec, act: CommunicativeAct, context: AnswerContext
) -> tuple[Any, str] | None:
    """The ground truth for scalar answers, with a description (None: nothing to compare)."""
    today = context.today
    if correct.today is not None:
        value: Any = {
            "year": today.year,
            "month": today.month - 1,
            "weekday": today.weekday(),
            "day_of_month": today.day,
            "season": season_of(today, context.southern_hemisphere),
        }[correct.today]
        return value, f"today's {correct.today}"
    if correct.place is not None:
        place = context.place.get(correct.place)
        return (None if place is None else normalize(place)), f"the configured {correct.place}"
    if correct.previous_minus is not None:
        base: Any = None
        if correct.previous_act is not None:
            key = correct.previous_act
            if "." not in key:
                key = f"{act.qualified_id.split('.')[0]}.{key}"
            base = context.previous.get(key)
        if base is None:
            base = correct.start
        if base is None:
            return None, "the previous answer"
        return float(
            base
        ) - correct.previous_minus, f"previous answer minus {correct.previous_minus:g}"
    if correct.value is not None:
        return correct.value, "the configured value"
    return None


def _points_for(answer: AnswerSpec, value: Any, correct: bool) -> float:
    if isinstance(answer.points, dict):
        return float(answer.points.get(str(value), 0.0))
    if answer.points is not None:
        return float(answer.points) if correct else 0.0
    return 0.0


def judge_answer(
    act: CommunicativeAct, raw_answer: Any, context: AnswerContext | None = None
) -> Judgement:
    """Judge ``raw_answer`` to ``act`` (None or an empty text means no answer)."""
    context = context or AnswerContext()
    answer = act.answer
    if raw_answer is None or (isinstance(raw_answer, str) and not raw_answer.strip()):
        return NO_ANSWER
    if answer is None:
        return Judgement(True, True, raw_answer, 0.0, "any answer")
    judgement = _judge(answer, act, raw_answer, context)
    if answer.score_first_attempt_only and context.attempt > 1 and judgement.points:
        judgement = Judgement(
            judgement.plausible,
            judgement.correct,
            judgement.value,
            0.0,
            judgement.detail + "; scored on the first attempt only",
        )
    return judgement


def _judge(
    answer: AnswerSpec, act: CommunicativeAct, raw: Any, context: AnswerContext
) -> Judgement:
    lang = context.lang
    kind = answer.type
    correct_spec = answer.correct
    if kind == "option":
        return _judge_option(answer, raw, lang)
    if kind == "yes_no":
        text = normalize(str(raw)) if not isinstance(raw, bool) else ("yes" if raw else "no")
        value = "yes" if text in _YES else "no" if text in _NO else None
        if value is None:
            first = text.split()[0] if text else ""
            value = "yes" if first in _YES else "no" if first in _NO else None
        if value is None:
            return Judgement(False, False, raw, 0.0, "not a yes or a no")
        return Judgement(True, True, value, _points_for(answer, value, True), value)
    if kind in ("number", "year", "day_of_month"):
        number = parse_number(raw)
        low = answer.min if answer.min is not None else {"year": 1900, "day_of_month": 1}.get(kind)
        high = (
            answer.max if answer.max is not None else {"year": 2200, "day_of_month": 31}.get(kind)
        )
        if (
            number is None
            or (low is not None and number < low)
            or (high is not None and number > high)
        ):
            return Judgement(False, False, raw, 0.0, f"not a plausible {kind.replace('_', ' ')}")
        number_value: float = int(number) if number.is_integer() else number
        return _compare(answer, act, number_value, context, f"{number_value}")
    if kind in ("month", "weekday"):
        table = _MONTHS if kind == "month" else _WEEKDAYS
        index = _word_index(raw, table)
        if index is None and kind == "month":
            number = parse_number(raw)
            index = int(number) - 1 if number is not None and 1 <= number <= 12 else None
        if index is None:
            return Judgement(False, False, raw, 0.0, f"not a {kind}")
        return _compare(answer, act, index, context, table["en"].split()[index])
    if kind == "season":
        words = normalize(str(raw)).split()
        season = next((_SEASONS[w] for w in words if w in _SEASONS), None)
        if season is None:
            return Judgement(False, False, raw, 0.0, "not a season")
        return _compare(answer, act, season, context, season)
    if kind in ("place", "word", "text", "sentence"):
        text = normalize(str(raw))
        if not text:
            return Judgement(False, False, raw, 0.0, "empty")
        if kind == "word" and len(text.split()) > 3:
            return Judgement(False, False, raw, 0.0, "more than a word or name")
        if kind == "sentence":
            minimum = correct_spec.min_words if correct_spec and correct_spec.min_words else 3
            ok = len(text.split()) >= minimum
            return Judgement(
                True, ok, text, _points_for(answer, text, ok), f"{len(text.split())} words"
            )
        return _compare_text(answer, act, text, context)
    if kind == "words":
        return _judge_words(answer, act, raw, context)
    if kind in ("detection", "motor", "drawing"):
        return _judge_detection(answer, raw)
    if kind == "pose":
        assert answer.pose is not None
        return judge_pose(answer.pose, raw, answer)
    return Judgement(True, True, raw, 0.0, "accepted")


def _option_candidates(option: OptionSpec) -> set[str]:
    candidates = {normalize(option.id), normalize(option.id.replace("_", " "))}
    texts = option.text
    if isinstance(texts, str):
        candidates.add(normalize(texts))
    elif isinstance(texts, list):
        candidates |= {normalize(t) for t in texts}
    else:
        for value in texts.values():
            candidates |= {normalize(v) for v in ([value] if isinstance(value, str) else value)}
    for synonyms in option.synonyms.values():
        candidates |= {normalize(s) for s in synonyms}
    return {c for c in candidates if c}


def _judge_option(answer: AnswerSpec, raw: Any, lang: str) -> Judgement:
    """An option by number (1-based), id, text or synonym: an exact match first, else the
    option whose longest candidate occurs in the answer as whole words."""
    options = answer.options
    chosen: OptionSpec | None = None
    text = normalize(str(raw))
    if isinstance(raw, int) and not isinstance(raw, bool) and 1 <= raw <= len(options):
        chosen = options[raw - 1]
    elif text.isdigit() and 1 <= int(text) <= len(options):
        chosen = options[int(text) - 1]
    else:
        candidates = [(option, _option_candidates(option)) for option in options]
        exact = [option for option, names in candidates if text in names]
        if exact:
            chosen = exact[0]
        else:
            padded = f" {text} "
            best = 0
            for option, names in candidates:
                for name in names:
                    if len(name) > best and f" {name} " in padded:
                        chosen, best = option, len(name)
    if chosen is None:
        return Judgement(False, False, raw, 0.0, "not one of the options")
    return Judgement(True, True, chosen.id, float(chosen.points), chosen.id)


def _compare(
    answer: AnswerSpec, act: CommunicativeAct, value: Any, context: AnswerContext, shown: str
) -> Judgement:
    spec = answer.correct
    if spec is None:
        return Judgement(True, True, value, _points_for(answer, value, True), shown)
    if spec.any_of is not None:
        allowed = {normalize(v) for v in _localized_list(spec.any_of, context.lang)}
        ok = normalize(str(value)) in allowed
        return Judgement(True, ok, value, _points_for(answer, value, ok), shown)
    expected = _expected(spec, act, context)
    if expected is None or expected[0] is None:
        return Judgement(True, False, value, 0.0, f"{shown}; no ground truth configured")
    truth, what = expected
    ok = value == truth or (
        isinstance(truth, float) and isinstance(value, int | float) and value == truth
    )
    return Judgement(True, ok, value, _points_for(answer, value, ok), f"{shown} vs {what} {truth}")


def _compare_text(
    answer: AnswerSpec, act: CommunicativeAct, text: str, context: AnswerContext
) -> Judgement:
    spec = answer.correct
    if spec is None:
        return Judgement(True, True, text, _points_for(answer, text, True), text)
    if spec.any_of is not None:
        allowed = {normalize(v) for v in _localized_list(spec.any_of, context.lang)}
        ok = text in allowed or any(a in text.split() or a == text for a in allowed)
        return Judgement(True, ok, text, _points_for(answer, text, ok), text)
    if spec.reversed_word is not None:
        word = spec.reversed_word
        target = word if isinstance(word, str) else word.get(context.lang) or word.get("en", "")
        ok = text.replace(" ", "") == normalize(target)[::-1]
        return Judgement(
            True, ok, text, _points_for(answer, text, ok), f"{text} vs {target} backwards"
        )
    expected = _expected(spec, act, context)
    if expected is None or expected[0] is None:
        return Judgement(True, False, text, 0.0, "no ground truth configured")
    truth = normalize(str(expected[0]))
    ok = text == truth or truth in text
    return Judgement(True, ok, text, _points_for(answer, text, ok), f"{text} vs {expected[1]}")


def _judge_words(
    answer: AnswerSpec, act: CommunicativeAct, raw: Any, context: AnswerContext
) -> Judgement:
    words = _words_of(raw)
    if not words:
        return Judgement(False, False, raw, 0.0, "no words")
    spec = answer.correct
    targets: tuple[str, ...] = ()
    if spec is not None and spec.words is not None:
        targets = target_words(answer, context.lang)
    elif spec is not None and spec.recall_of is not None:
        key = (
            spec.recall_of
            if "." in spec.recall_of
            else f"{act.qualified_id.split('.')[0]}.{spec.recall_of}"
        )
        targets = tuple(context.targets.get(key, ()))
    if not targets:
        return Judgement(True, True, words, 0.0, "words")
    found = [t for t in targets if t in words]
    each = float(answer.points) if isinstance(answer.points, int | float) else 1.0
    ok = len(found) == len(targets)
    return Judgement(True, ok, found, each * len(found), f"{len(found)} of {len(targets)} words")


def _judge_detection(answer: AnswerSpec, raw: Any) -> Judgement:
    """Detections: True/False, or a dict with ``detected``/``done``, ``seconds``, ``overshoot``,
    ``steps`` (steps of a command done)."""
    if isinstance(raw, bool):
        detected, info = raw, {"detected": raw}
    elif isinstance(raw, Mapping):
        info = dict(raw)
        detected = bool(info.get("detected", info.get("done", info.get("accepted", False))))
    else:
        detected, info = bool(raw), {"detected": bool(raw)}
    if not detected:
        return Judgement(False, False, info, 0.0, "not detected")
    if info.get("overshoot"):
        return Judgement(False, False, info, 0.0, "went further than asked")
    steps = info.get("steps")
    if isinstance(steps, int | float) and not isinstance(steps, bool):
        each = float(answer.points) if isinstance(answer.points, int | float) else 1.0
        return Judgement(True, True, info, each * float(steps), f"{steps:g} steps done")
    return Judgement(True, True, info, _points_for(answer, "done", True), "done")


def judge_pose(pose: PoseSpec, raw: Any, answer: AnswerSpec | None = None) -> Judgement:
    """An observed pose ``{"left": {joint: deg}, "right": {...}, "held_s": s}`` against the
    target: an arm is right when every joint is within tolerance; the pose is correct when both
    arms are right and it was held long enough. ``value["wrong_arm"]`` says which to correct."""
    if not isinstance(raw, Mapping):
        return Judgement(False, False, raw, 0.0, "no pose observed")
    results: dict[str, bool] = {}
    for side in ("left", "right"):
        observed = raw.get(side)
        target = getattr(pose, side).model_dump()
        if not isinstance(observed, Mapping):
            results[side] = False
            continue
        results[side] = all(
            abs(float(observed.get(joint, 0.0)) - float(angle)) <= pose.tolerance_deg
            for joint, angle in target.items()
        )
    held = float(raw.get("held_s", 0.0))
    wrong = [side for side, ok in results.items() if not ok]
    wrong_arm = None if not wrong else ("both" if len(wrong) == 2 else wrong[0])
    correct = not wrong and held >= pose.hold_s
    value = {
        "left_ok": results["left"],
        "right_ok": results["right"],
        "held_s": held,
        "wrong_arm": wrong_arm,
    }
    points = 1.0 if correct else 0.0
    if answer is not None and isinstance(answer.points, int | float):
        points = float(answer.points) if correct else 0.0
    detail = (
        "pose right" if correct else (f"wrong arm: {wrong_arm}" if wrong_arm else f"held {held:g}s")
    )
    return Judgement(True, correct, value, points, detail)
