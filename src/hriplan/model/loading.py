"""Reading task files: YAML with line numbers, pydantic validation, errors that point home.

Every error names the YAML path (``components[3].acts[0].answer.type``) and the line it is
on, so that a clinician can find and fix it.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from importlib import resources
from io import StringIO
from pathlib import Path
from typing import Any

from pydantic import ValidationError
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError

from hriplan.errors import TaskFileError
from hriplan.model.taskfile import TaskFile

TASKS_PACKAGE = "hriplan.tasks"


def format_yaml_path(path: Sequence[str | int]) -> str:
    """``("components", 3, "acts")`` -> ``components[3].acts``."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


class LineMap:
    """Line (1-based) of every node of a round-trip-loaded YAML document."""

    def __init__(self, document: Any) -> None:
        self._document = document

    def line_of(self, path: Sequence[str | int]) -> int | None:
        """Line of the deepest node of ``path`` that exists (None if the document is empty)."""
        node = self._document
        line: int | None = _own_line(node)
        for part in path:
            if isinstance(node, CommentedMap) and part in node:
                key_line = node.lc.key(part)[0] + 1 if node.lc.data else None
                line = key_line if key_line is not None else line
                node = node[part]
            elif isinstance(node, CommentedSeq) and isinstance(part, int) and part < len(node):
                item_line = node.lc.item(part)[0] + 1 if node.lc.data else None
                line = item_line if item_line is not None else line
                node = node[part]
            else:
                break
        return line


def _own_line(node: Any) -> int | None:
    lc = getattr(node, "lc", None)
    return None if lc is None or lc.line is None else int(lc.line) + 1


def _plain(node: Any) -> Any:
    """ruamel's commented containers -> plain dicts and lists."""
    if isinstance(node, dict):
        return {str(key): _plain(value) for key, value in node.items()}
    if isinstance(node, list):
        return [_plain(value) for value in node]
    return node


_HINTS = {
    "extra_forbidden": "remove the field or check its spelling (see `hriplan task schema`)",
    "missing": "add the field",
    "literal_error": "use one of the allowed values",
    "int_parsing": "write a whole number",
    "float_parsing": "write a number",
    "string_type": "write a text (quote it if it looks like a number or yes/no)",
    "too_short": "add at least one entry",
    "greater_than_equal": "use a larger value",
    "greater_than": "use a larger value",
}


def _clean_loc(loc: Sequence[Any]) -> list[str | int]:
    """Drop pydantic's union-branch labels (``str``, ``list[str]``…) from a location."""
    cleaned: list[str | int] = []
    for part in loc:
        if isinstance(part, int):
            cleaned.append(part)
        elif (
            isinstance(part, str) and ("[" in part or part in {"str", "int", "float", "bool"})
        ) or (isinstance(part, str) and part.endswith("Spec") and part[:1].isupper()):
            continue
        else:
            cleaned.append(str(part))
    return cleaned


def parse_task_text(text: str, file: str | None = None) -> tuple[TaskFile, LineMap]:
    """Parse YAML text into a validated TaskFile plus its line map."""
    yaml = YAML(typ="rt")
    try:
        document = yaml.load(StringIO(text))
    except MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        raise TaskFileError(
            f"not valid YAML: {error.problem or error.context}",
            file=file,
            line=None if mark is None else mark.line + 1,
            column=None if mark is None else mark.column + 1,
            hint="check indentation and that every `key: value` has a space after the colon",
        ) from None
    if not isinstance(document, dict):
        raise TaskFileError(
            "a task file must be a YAML mapping with at least `title` and `components`",
            file=file,
            line=1,
            hint="start from the example in docs/tasks.md",
        )
    lines = LineMap(document)
    try:
        task = TaskFile.model_validate(_plain(document))
    except ValidationError as error:
        raise _first_error(error, lines, file) from None
    if task.id is None and file is not None:
        task = task.model_copy(update={"id": Path(file).stem})
    return task.model_copy(update={"source_file": file}), lines


def _first_error(error: ValidationError, lines: LineMap, file: str | None) -> TaskFileError:
    details = error.errors()
    # Unions report one error per branch; the most specific (deepest) one reads best.
    detail = max(details, key=lambda item: len(_clean_loc(item["loc"])))
    loc = _clean_loc(detail["loc"])
    path = format_yaml_path(loc)
    others = len({format_yaml_path(_clean_loc(item["loc"])) for item in details}) - 1
    message = str(detail["msg"])
    if detail["type"] == "extra_forbidden" and loc:
        message = f"unknown field {loc[-1]!r}"
    if others > 0:
        message += f" (and {others} more problem{'s' if others > 1 else ''})"
    return TaskFileError(
        message,
        yaml_path=path,
        file=file,
        line=lines.line_of(loc),
        hint=_HINTS.get(detail["type"], "see `hriplan task schema` for what this field takes"),
    )


def shipped_task_path(name: str) -> Path | None:
    """Path of a shipped task file called ``name`` (``barthel``), or None."""
    candidate = resources.files(TASKS_PACKAGE).joinpath(f"{name}.yaml")
    path = Path(str(candidate))
    return path if path.is_file() else None


def list_tasks() -> list[str]:
    """Names of the shipped task files, sorted."""
    folder = Path(str(resources.files(TASKS_PACKAGE)))
    return sorted(path.stem for path in folder.glob("*.yaml"))


def resolve_task_path(path_or_name: str | Path) -> Path:
    """A file path as given, or the shipped task of that name."""
    path = Path(path_or_name)
    if path.is_file():
        return path
    if isinstance(path_or_name, str) and "/" not in path_or_name and not path.suffix:
        shipped = shipped_task_path(path_or_name)
        if shipped is not None:
            return shipped
    raise TaskFileError(
        f"no task file {str(path_or_name)!r}",
        hint=f"give a path to a .yaml file or one of the shipped tasks: {', '.join(list_tasks())}",
    )


def load_task_with_lines(path_or_name: str | Path) -> tuple[TaskFile, LineMap]:
    """Load a task file with its line map (cached while the file is unchanged)."""
    path = resolve_task_path(path_or_name)
    try:
        status = path.stat()
    except OSError as error:
        raise TaskFileError(
            f"cannot read the task file: {error.strerror}", file=str(path)
        ) from None
    return _load_cached(str(path), status.st_mtime_ns, status.st_size)


@lru_cache(maxsize=64)
def _load_cached(path: str, mtime_ns: int, size: int) -> tuple[TaskFile, LineMap]:
    """Round-trip YAML parsing (kept for line numbers) is slow; task models are immutable,
    so a file is parsed again only when its modification time or size changes."""
    del mtime_ns, size  # only part of the cache key
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise TaskFileError(f"cannot read the task file: {error.strerror}", file=path) from None
    return parse_task_text(text, file=path)


def load_task(path_or_name: str | Path) -> TaskFile:
    """Load and validate a task file (a path, or the name of a shipped task such as ``barthel``)."""
    return load_task_with_lines(path_or_name)[0]
