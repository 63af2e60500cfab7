"""FHIR in: a FHIR R4 Questionnaire becomes a task file a robot can run.

What maps (``ItemProblem`` names everything else, by linkId):

=================================  ===========================================================
FHIR item                          task file
=================================  ===========================================================
``group``                          a component (title = the group's text); nested groups
                                   become components of their own, in order
``display``                        a ``say`` act
``choice`` with ``answerOption``   an ``option`` answer; points from the ``ordinalValue`` or
(R5: ``coding``)                   ``itemWeight`` extension (on the option or its coding);
                                   LOINC Yes/No (LA33-6/LA32-8) or yes/no codes: ``yes_no``
``boolean``                        ``yes_no``
``integer``, ``decimal``           ``number`` (``minValue``/``maxValue`` as bounds)
``string``, ``text``               ``text``
``date``                           ``text`` (a spoken date, kept as said: hriplan has no
                                   date answer type; noted)
=================================  ===========================================================

Not mapped: items whose options live only in a ValueSet, calculated or read-only items (the
total is computed from the item points), and the types a spoken interview cannot ask
(``attachment``, ``reference``, ``url``, ``quantity``, ``time``, ``dateTime``…). Conditions
(``enableWhen``) and repeats are dropped with a note.

A Questionnaire hriplan exported (``records.fhir``) carries ``urn:hriplan:fhir:*`` extensions
with the exact answer types, scoring and disclaimer, so importing it gives the same task.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hriplan.errors import HriplanError, TaskFileError
from hriplan.model.checks import check_task
from hriplan.model.loading import parse_task_text
from hriplan.model.taskfile import TaskFile
from hriplan.records.fhir import (
    EXT_ANSWER_SPEC,
    EXT_ANSWER_TYPE,
    EXT_DISCLAIMER,
    EXT_LANGUAGES,
    EXT_SCORING,
    EXT_SETTINGS,
    ITEM_WEIGHT,
    LOINC,
    MAX_VALUE,
    MIN_VALUE,
    NO,
    ORDINAL_VALUE,
    TRANSLATION,
    YES,
)
from hriplan.textio import read_text_file

WEIGHT_URLS = (
    ORDINAL_VALUE,
    ITEM_WEIGHT,
    "http://hl7.org/fhir/StructureDefinition/iso21090-CO-value",
    "http://hl7.org/fhir/StructureDefinition/questionnaire-ordinalValue",
)
HIDDEN = "http://hl7.org/fhir/StructureDefinition/questionnaire-hidden"
CALCULATED_URLS = (
    "http://hl7.org/fhir/uv/sdc/StructureDefinition/sdc-questionnaire-calculatedExpression",
    "http://hl7.org/fhir/StructureDefinition/cqf-calculatedValue",
)
DO_TYPES = {"detection", "motor", "pose", "drawing"}
"""hriplan answer types the robot observes (``do`` acts), restored from our own exports."""
ANSWER_TYPES = {
    "option", "yes_no", "number", "year", "season", "month", "weekday", "day_of_month",
    "place", "word", "words", "text", "sentence", "detection", "motor", "pose", "drawing",
}  # fmt: skip
_YES_CODES = {"yes", "y", "true", "si", YES["code"].lower()}
_NO_CODES = {"no", "n", "false", NO["code"].lower()}


@dataclass(frozen=True, slots=True)
class ItemProblem:
    """An item not mapped (or mapped with a loss), named by its linkId."""

    link_id: str
    item_type: str
    reason: str


@dataclass(frozen=True, slots=True)
class ImportResult:
    """The task file made from a Questionnaire, and what did not make it."""

    task: TaskFile
    yaml_text: str
    mapped: int
    unmapped: tuple[ItemProblem, ...]
    notes: tuple[ItemProblem, ...]


def _slug(raw: str, fallback: str = "item") -> str:
    name = re.sub(r"[^a-z0-9_]+", "_", raw.strip().lower()).strip("_")
    if not name:
        name = fallback
    return name if name[0].isalpha() else f"{fallback[:1] or 'q'}{name}"


class _Importer:
    """One import: walks the items, collects components, codes and what did not map."""

    def __init__(self, questionnaire: Mapping[str, Any], source: str) -> None:
        self.q = questionnaire
        self.source = source
        self.primary = str(questionnaire.get("language") or "en").split("-")[0]
        self.languages: list[str] = [self.primary]
        self.unmapped: list[ItemProblem] = []
        self.notes: list[ItemProblem] = []
        self.mapped = 0
        self.component_ids: set[str] = set()
        self.codes: list[dict[str, Any]] = []

    # --- texts ------------------------------------------------------------------------
    def texts(self, holder: Mapping[str, Any], name: str) -> dict[str, str]:
        """{language: text} of a string element and its ``translation`` extensions."""
        found: dict[str, str] = {}
        value = holder.get(name)
        if isinstance(value, str) and value.strip():
            found[self.primary] = value
        extra = holder.get(f"_{name}")
        for ext in (extra or {}).get("extension") or () if isinstance(extra, Mapping) else ():
            if not isinstance(ext, Mapping) or ext.get("url") != TRANSLATION:
                continue
            nested = ext.get("extension")
            parts = {  # a malformed part (not an object, no string url) is no translation
                e["url"]: e
                for e in (nested if isinstance(nested, list) else ())
                if isinstance(e, Mapping) and isinstance(e.get("url"), str)
            }
            lang = (parts.get("lang") or {}).get("valueCode")
            content = (parts.get("content") or {}).get("valueString")
            if isinstance(lang, str) and isinstance(content, str) and content.strip():
                lang = lang.split("-")[0]
                found[lang] = content
                if lang not in self.languages:
                    self.languages.append(lang)
        return found

    def text_value(self, texts: Mapping[str, str]) -> Any:
        if len(texts) == 1 and self.primary in texts:
            return texts[self.primary]
        return dict(texts)

    # --- ids --------------------------------------------------------------------------
    def component_id(self, link_id: str) -> str:
        base = _slug(link_id, "c")
        name, n = base, 2
        while name in self.component_ids:
            name, n = f"{base}_{n}", n + 1
        self.component_ids.add(name)
        return name

    # --- items ------------------------------------------------------------------------
    def run(self) -> list[dict[str, Any]]:
        items = self.q.get("item")
        if not isinstance(items, list) or not items:
            raise HriplanError(
                "the Questionnaire has no items", file=self.source, hint="nothing to ask"
            )
        components: list[dict[str, Any]] = []
        for item in items:
            components.extend(self.top_level(item))
        return components

    def top_level(self, item: Mapping[str, Any]) -> list[dict[str, Any]]:
        if not isinstance(item, Mapping):
            return []
        kind = str(item.get("type", ""))
        link_id = str(item.get("linkId", ""))
        if kind == "group":
            return self.group(item)
        acts = self.acts_of(item, prefix=link_id)
        if not acts:
            return []
        cid = self.component_id(link_id)
        component: dict[str, Any] = {"id": cid, "acts": _unique_act_ids(acts)}
        title = self.texts(item, "text")
        if title and "say" not in acts[0]:
            component["title"] = self.text_value(title)
        self.item_codes(item, cid)
        return [component]

    def acts_of(self, item: Mapping[str, Any], *, prefix: str) -> list[dict[str, Any]]:
        """The item's act, then the acts of items nested under it (asked right after it)."""
        act = self.act(item, prefix=prefix)
        acts = [] if act is None else [act]
        for child in item.get("item") or ():
            if not isinstance(child, Mapping):
                continue
            if child.get("type") == "group":
                self.unmap(child, "a group nested under a question")
                continue
            self.notes.append(
                ItemProblem(
                    str(child.get("linkId", "?")),
                    str(child.get("type", "?")),
                    f"nested under {item.get('linkId')!r}: asked right after it",
                )
            )
            acts.extend(self.acts_of(child, prefix=prefix))
        return acts

    def group(self, item: Mapping[str, Any]) -> list[dict[str, Any]]:
        link_id = str(item.get("linkId", ""))
        cid = self.component_id(link_id)
        acts: list[dict[str, Any]] = []
        after: list[dict[str, Any]] = []
        for child in item.get("item") or ():
            if not isinstance(child, Mapping):
                continue
            if child.get("type") == "group":
                after.extend(self.group(child))
                continue
            acts.extend(self.acts_of(child, prefix=link_id))
        self.conditions(item)
        result: list[dict[str, Any]] = []
        if acts:
            component: dict[str, Any] = {"id": cid, "acts": _unique_act_ids(acts)}
            title = self.texts(item, "text")
            if title:
                component["title"] = self.text_value(title)
            for key, value in _settings_of(item).items():
                component.setdefault(key, value)
            self.item_codes(item, cid)
            result.append(component)
        return result + after

    def item_codes(self, item: Mapping[str, Any], component: str) -> None:
        for coding in _members(item.get("code")):
            if isinstance(coding, Mapping) and coding.get("code"):
                self.codes.append(
                    {
                        "item": component,
                        "code": str(coding["code"]),
                        "display": str(coding.get("display") or coding["code"]),
                        "system": str(coding.get("system") or LOINC),
                        "source": f"FHIR Questionnaire {self.q.get('url') or self.source}",
                    }
                )

    def conditions(self, item: Mapping[str, Any]) -> None:
        link_id = str(item.get("linkId", ""))
        if item.get("enableWhen"):
            self.notes.append(
                ItemProblem(link_id, str(item.get("type")), "asked always: enableWhen dropped")
            )
        if item.get("repeats"):
            self.notes.append(
                ItemProblem(link_id, str(item.get("type")), "repeats dropped: asked once")
            )

    def unmap(self, item: Mapping[str, Any], reason: str) -> None:
        self.unmapped.append(
            ItemProblem(str(item.get("linkId", "?")), str(item.get("type", "?")), reason)
        )

    def act(self, item: Mapping[str, Any], *, prefix: str) -> dict[str, Any] | None:
        """One non-group item as an act (None, recorded as unmapped, if it cannot be one)."""
        kind = str(item.get("type", ""))
        link_id = str(item.get("linkId", ""))
        local = link_id[len(prefix) + 1 :] if link_id.startswith(prefix + ".") else link_id
        act_id = _slug(local, "a")
        text = self.texts(item, "text")
        extensions = {str(e.get("url")): e for e in item.get("extension") or ()}
        if kind == "display":
            if not text or link_id.endswith(".empty"):
                return None
            act: dict[str, Any] = {"say": self.text_value(text)}
            if not link_id.endswith("_say"):  # our export's mark: the compiler names it
                act = {"id": act_id} | act
            return _with_settings(act, item, "say")
        if (extensions.get(HIDDEN) or {}).get("valueBoolean") is True:
            self.unmap(item, "hidden: not shown to the patient")
            return None
        if any(url in extensions for url in CALCULATED_URLS) or item.get("readOnly"):
            self.unmap(item, "calculated or read-only: hriplan computes totals from item points")
            return None
        if not text:
            self.unmap(item, "no question text to ask")
            return None
        own_type = (extensions.get(EXT_ANSWER_TYPE) or {}).get("valueCode")
        answer = self.answer(item, kind, own_type if own_type in ANSWER_TYPES else None)
        if answer is None:
            return None
        self.conditions(item)
        self.mapped += 1
        verb = "do" if answer["type"] in DO_TYPES else "ask"
        rest = (extensions.get(EXT_ANSWER_SPEC) or {}).get("valueString")
        if isinstance(rest, str):
            try:
                spec = json.loads(rest)
            except ValueError:
                spec = None
            if isinstance(spec, dict):
                answer.update({k: v for k, v in spec.items() if k not in ("type", "options")})
        if answer["type"] == "pose" and "pose" not in answer:
            self.mapped -= 1
            self.unmap(item, "a pose item without its target joint angles")
            return None
        return _with_settings(
            {"id": act_id, verb: self.text_value(text), "answer": answer}, item, verb
        )

    def answer(
        self, item: Mapping[str, Any], kind: str, own_type: str | None
    ) -> dict[str, Any] | None:
        link_id = str(item.get("linkId", ""))
        if kind in ("choice", "open-choice", "coding"):  # ``coding``: R5's name for choice
            return self.choice(item, kind, own_type)
        if own_type is not None and kind in ("boolean", "integer", "decimal", "string", "text"):
            answer: dict[str, Any] = {"type": own_type}
            self.bounds(item, answer)
            return answer
        if kind == "boolean":
            return {"type": "yes_no"}
        if kind in ("integer", "decimal"):
            answer = {"type": "number"}
            self.bounds(item, answer)
            return answer
        if kind in ("string", "text"):
            return {"type": "text"}
        if kind == "date":
            self.notes.append(
                ItemProblem(link_id, kind, "asked as free text: hriplan has no date answer type")
            )
            return {"type": "text"}
        self.unmap(item, f"a spoken interview cannot ask an item of type {kind or 'none'!r}")
        return None

    def bounds(self, item: Mapping[str, Any], answer: dict[str, Any]) -> None:
        for ext in item.get("extension") or ():
            for url, key in ((MIN_VALUE, "min"), (MAX_VALUE, "max")):
                if ext.get("url") == url:
                    value = ext.get("valueInteger", ext.get("valueDecimal"))
                    if isinstance(value, int | float):
                        answer[key] = value

    def choice(
        self, item: Mapping[str, Any], kind: str, own_type: str | None
    ) -> dict[str, Any] | None:
        link_id = str(item.get("linkId", ""))
        raw_options = item.get("answerOption") or []
        if not raw_options:
            where = item.get("answerValueSet")
            self.unmap(
                item,
                f"its options are only in the ValueSet {where}: list them as answerOption"
                if where
                else "a choice without options",
            )
            return None
        options: list[dict[str, Any]] = []
        seen: set[str] = set()
        for raw in raw_options:
            option = self.option(raw, len(options) + 1)
            if option is None:
                self.unmap(item, "an option is neither a Coding, a string nor a number")
                return None
            base, n = option["id"], 2
            while option["id"] in seen:
                option["id"], n = f"{base}_{n}", n + 1
            seen.add(option["id"])
            options.append(option)
        if kind == "open-choice":
            self.notes.append(ItemProblem(link_id, kind, "only the listed options are accepted"))
        codes = {str(o.pop("_code")).lower() for o in options}
        yes = [o for o in options if o["_yes"] is True]
        no = [o for o in options if o["_yes"] is False]
        as_yes_no = own_type == "yes_no" or (own_type is None and len(options) == 2)
        if as_yes_no and len(yes) == 1 and len(no) == 1 and codes:
            points = {"yes": yes[0]["points"], "no": no[0]["points"]}
            answer: dict[str, Any] = {"type": "yes_no"}
            kept = {key: value for key, value in points.items() if value}
            if kept:
                answer["points"] = kept
            return answer
        for option in options:
            option.pop("_yes")
            if not option["points"]:
                option.pop("points")
        return {"type": "option", "options": options}

    def option(self, raw: Mapping[str, Any], position: int) -> dict[str, Any] | None:
        weight = _weight(raw)
        coding = raw.get("valueCoding")
        if isinstance(coding, Mapping) and (coding.get("code") or coding.get("display")):
            code = str(coding.get("code") or coding.get("display"))
            weight = weight if weight is not None else _weight(coding)
            texts = self.texts(coding, "display") or {self.primary: code}
            yes = _yes_no(code, texts.get(self.primary, ""))
            return {
                "id": _slug(code, "o"),
                "text": self.text_value(texts),
                "points": float(weight or 0.0),
                "_code": code,
                "_yes": yes,
            } | _settings_of(raw)
        for key in ("valueString", "valueInteger", "valueDate"):
            if key in raw:
                text = str(raw[key])
                return {
                    "id": _slug(text, "o") if key != "valueInteger" else f"o{text}",
                    "text": text,
                    "points": float(weight or 0.0),
                    "_code": text,
                    "_yes": _yes_no(text, text),
                }
        del position
        return None


def _members(value: Any) -> list[Any]:
    return value if isinstance(value, list) else []


def _settings_of(holder: Mapping[str, Any]) -> dict[str, Any]:
    """hriplan-only settings our own export left in ``urn:hriplan:fhir:settings``."""
    for ext in holder.get("extension") or ():
        if ext.get("url") == EXT_SETTINGS and isinstance(ext.get("valueString"), str):
            try:
                data = json.loads(ext["valueString"])
            except ValueError:
                return {}
            return data if isinstance(data, dict) else {}
    return {}


def _weight(holder: Mapping[str, Any]) -> float | None:
    for ext in holder.get("extension") or ():
        if ext.get("url") in WEIGHT_URLS:
            value = ext.get("valueDecimal", ext.get("valueInteger"))
            if isinstance(value, int | float):
                return float(value)
    return None


def _yes_no(code: str, display: str) -> bool | None:
    for candidate in (code.lower(), display.strip().lower()):
        if candidate in _YES_CODES:
            return True
        if candidate in _NO_CODES:
            return False
    return None


def _with_settings(act: dict[str, Any], item: Mapping[str, Any], verb: str) -> dict[str, Any]:
    settings = _settings_of(item)
    if "text" in settings:  # all phrasings, where FHIR kept the first
        act[verb] = settings.pop("text")
    wanted = settings.pop("verb", verb)
    if wanted in ("ask", "do") and wanted != verb and verb in act:
        act = {key: value for key, value in act.items() if key != verb} | {wanted: act[verb]}
    for key, value in settings.items():
        act.setdefault(key, value)
    return act


def _ordered(component: dict[str, Any]) -> dict[str, Any]:
    """id, title, then the rest (as people write task files)."""
    head = {key: component[key] for key in ("id", "title") if key in component}
    return head | {key: value for key, value in component.items() if key not in head}


def _unique_act_ids(acts: list[dict[str, Any]]) -> list[dict[str, Any]]:
    seen: set[str] = set()
    for act in acts:
        if "id" not in act:
            continue
        base, n = act["id"], 2
        while act["id"] in seen:
            act["id"], n = f"{base}_{n}", n + 1
        seen.add(act["id"])
    return acts


def _has_question(component: Mapping[str, Any]) -> bool:
    return any("ask" in act or "do" in act for act in component["acts"])


def _task_id(questionnaire: Mapping[str, Any], source: str) -> str:
    url = str(questionnaire.get("url") or "")
    if url.startswith("urn:hriplan:questionnaire:"):
        return url.rsplit(":", 1)[1]
    for key in ("name", "id"):
        value = questionnaire.get(key)
        if isinstance(value, str) and value.strip():
            return _slug(value, "q")
    return _slug(Path(source).stem, "q")


def import_questionnaire(
    questionnaire: Mapping[str, Any], *, source: str = "questionnaire", task_id: str | None = None
) -> ImportResult:
    """Map a Questionnaire (parsed JSON) to a task file; raises HriplanError if it is none."""
    if not isinstance(questionnaire, Mapping):
        raise HriplanError("not a FHIR Questionnaire: not a JSON object", file=source)
    questionnaire = _clean(questionnaire)
    if questionnaire.get("resourceType") != "Questionnaire":
        raise HriplanError(
            f"not a FHIR Questionnaire: resourceType is {questionnaire.get('resourceType')!r}",
            file=source,
            hint="give a Questionnaire resource (or a Bundle holding one)",
        )
    importer = _Importer(questionnaire, source)
    components = importer.run()
    if not any(_has_question(c) for c in components):
        raise HriplanError(
            "no item of the Questionnaire could be mapped to a question",
            file=source,
            hint="; ".join(f"{p.link_id}: {p.reason}" for p in importer.unmapped[:5]) or None,
        )
    title = importer.texts(questionnaire, "title") or {
        importer.primary: str(
            questionnaire.get("name") or questionnaire.get("id") or "Questionnaire"
        )
    }
    extensions = {str(e.get("url")): e for e in questionnaire.get("extension") or ()}
    own_languages = (extensions.get(EXT_LANGUAGES) or {}).get("valueString")
    if isinstance(own_languages, str) and own_languages.split():
        languages = own_languages.split()
    else:
        languages = importer.languages
    if components and _has_question(components[0]):
        intro = {
            lang: f"I am going to ask you some questions: {text}." for lang, text in title.items()
        }
        if questionnaire.get("description"):
            intro[importer.primary] = str(questionnaire["description"])
        components.insert(0, {"id": importer.component_id("intro"), "acts": [{"say": intro}]})
    if _has_question(components[-1]):
        components.append(
            {
                "id": importer.component_id("farewell"),
                "acts": [{"say": "Thank you. That was the last question."}],
            }
        )
    data: dict[str, Any] = {
        "id": task_id or _task_id(questionnaire, source),
        "title": importer.text_value(title),
    }
    if questionnaire.get("description"):
        data["description"] = " ".join(str(questionnaire["description"]).split())
    data["languages"] = languages
    disclaimer = {
        str(parts.get("lang", {}).get("valueCode")): str(
            parts.get("content", {}).get("valueString")
        )
        for ext in questionnaire.get("extension") or ()
        if ext.get("url") == EXT_DISCLAIMER
        for parts in [{e.get("url"): e for e in ext.get("extension") or ()}]
    }
    if disclaimer:
        data["disclaimer"] = disclaimer
    settings = _settings_of(questionnaire)
    own_codes = settings.pop("codes", None)  # with their sources, as the task file had them
    for key, value in settings.items():
        data.setdefault(key, value)
    data["components"] = [_ordered(component) for component in components]
    data["scoring"] = _scoring(extensions, components, importer, source)
    codes = own_codes or _total_codes(questionnaire, source) + importer.codes
    if codes:
        data["codes"] = codes
    header = (
        f"# Imported from the FHIR Questionnaire {questionnaire.get('url') or source}"
        f" by `hriplan task import`.\n"
    )
    for problem in importer.unmapped:
        header += f"# not mapped: {problem.link_id} ({problem.item_type}): {problem.reason}\n"
    for note in importer.notes:
        header += f"# note: {note.link_id}: {note.reason}\n"
    text = header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)
    try:
        task, lines = parse_task_text(text, file=source)
    except TaskFileError as error:
        raise HriplanError(
            f"the imported task is not valid: {error.message}",
            file=source,
            hint="this is a bug in the import; please report the Questionnaire",
        ) from None
    errors = [issue for issue in check_task(task, lines=lines) if issue.is_error]
    if errors:
        raise HriplanError(
            f"the imported task does not check: {errors[0].message} [{errors[0].yaml_path}]",
            file=source,
            hint=errors[0].hint,
        )
    return ImportResult(
        task=task,
        yaml_text=text,
        mapped=importer.mapped,
        unmapped=tuple(importer.unmapped),
        notes=tuple(importer.notes),
    )


def _scoring(
    extensions: Mapping[str, Any],
    components: Sequence[Mapping[str, Any]],
    importer: _Importer,
    source: str,
) -> dict[str, Any]:
    own = (extensions.get(EXT_SCORING) or {}).get("valueString")
    if isinstance(own, str):
        try:
            carried = json.loads(own)
        except ValueError:
            importer.notes.append(ItemProblem("(questionnaire)", "extension", "bad scoring JSON"))
        else:
            if isinstance(carried, dict):
                return dict(carried)
    top = 0.0
    for component in components:
        for act in component["acts"]:
            answer = act.get("answer") or {}
            if answer.get("type") == "option":
                top += max((float(o.get("points", 0.0)) for o in answer["options"]), default=0.0)
            elif answer.get("type") == "yes_no" and isinstance(answer.get("points"), dict):
                top += max(answer["points"].values(), default=0.0)
    scoring: dict[str, Any] = {"method": "sum"}
    if top > 0:
        scoring["max"] = top
        scoring["note"] = f"Sum of the option weights of {source}; no interpretation bands."
    return scoring


def _total_codes(questionnaire: Mapping[str, Any], source: str) -> list[dict[str, Any]]:
    codes = []
    for coding in _members(questionnaire.get("code")):
        if isinstance(coding, Mapping) and coding.get("code"):
            codes.append(
                {
                    "code": str(coding["code"]),
                    "display": str(coding.get("display") or coding["code"]),
                    "system": str(coding.get("system") or LOINC),
                    "source": f"FHIR Questionnaire {questionnaire.get('url') or source}",
                }
            )
    return codes


LIST_KEYS = frozenset({"item", "extension", "answerOption", "enableWhen", "entry"})
"""Keys that are lists of objects wherever they occur (``code`` is not: a Coding's is text)."""


def _clean(node: Any) -> Any:
    """The JSON with every list element FHIR defines as a list of objects made one: a list
    given as anything else counts as empty, and non-object members are dropped. Malformed
    input then maps (or is reported) instead of failing deep inside the mapping."""
    if isinstance(node, Mapping):
        cleaned: dict[str, Any] = {}
        for key, value in node.items():
            if key in LIST_KEYS:
                members = value if isinstance(value, list) else []
                cleaned[key] = [_clean(m) for m in members if isinstance(m, Mapping)]
            else:
                cleaned[key] = _clean(value)
        return cleaned
    if isinstance(node, list):
        return [_clean(member) for member in node]
    return node


def questionnaire_of(data: Any, source: str) -> Mapping[str, Any]:
    """The Questionnaire in parsed JSON: itself, or the one Questionnaire of a Bundle."""
    if not isinstance(data, Mapping):
        raise HriplanError(
            f"not a FHIR Questionnaire: the JSON is a {type(data).__name__}, not an object",
            file=source,
            hint="give a Questionnaire resource in FHIR JSON",
        )
    cleaned: dict[str, Any] = dict(_clean(data))
    if cleaned.get("resourceType") == "Bundle":
        found: list[Mapping[str, Any]] = [
            entry["resource"]
            for entry in cleaned.get("entry") or ()
            if isinstance(entry, Mapping)
            and isinstance(entry.get("resource"), Mapping)
            and entry["resource"].get("resourceType") == "Questionnaire"
        ]
        if len(found) != 1:
            raise HriplanError(
                f"the Bundle holds {len(found)} Questionnaires, not one",
                file=source,
                hint="extract the Questionnaire to import into its own file",
            )
        return found[0]
    return cleaned


def import_questionnaire_file(path: str | Path, *, task_id: str | None = None) -> ImportResult:
    """Read a Questionnaire JSON file and import it."""
    source = str(path)
    text = read_text_file(path, what="Questionnaire", legacy=False)  # JSON is UTF-8 (RFC 8259)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise HriplanError(
            f"not valid JSON: {error.msg}",
            file=source,
            line=error.lineno,
            column=error.colno,
            hint="a FHIR Questionnaire in JSON (XML is not read)",
        ) from None
    return import_questionnaire(questionnaire_of(data, source), source=source, task_id=task_id)
