"""Task files load fast (libyaml) with ruamel.yaml's YAML 1.2 meaning, and errors keep
their YAML path and line even in a task of a thousand components."""

from __future__ import annotations

import datetime
import math
from io import StringIO
from pathlib import Path
from typing import Any

import pytest
from ruamel.yaml import YAML

from hriplan.errors import TaskFileError
from hriplan.model import check_task, compile_task, list_tasks, parse_task_text
from hriplan.model.loading import (
    LineMap,
    SourceLineMap,
    TaskYamlLoader,
    load_yaml_data,
    shipped_task_path,
)

SCALARS = """\
a: yes
b: no
c: on
d: 010
e: 0o17
f: 0x1f
g: 1_000
h: 1.5
i: .inf
j: ~
k:
m: 1:30
n: True
o: 1e3
p: -12
q: '='
s: 3.
t: .5
u: "123"
v: -.inf
w: [1, 'x', null, false, {y: 2}]
x: &shared {z: 1}
y: *shared
1: a number as key
"""


def _round_trip(text: str) -> Any:
    """What the round-trip loader (the reference for the meaning of a task file) reads."""

    def plain(node: Any) -> Any:
        if isinstance(node, dict):
            return {str(key): plain(value) for key, value in node.items()}
        if isinstance(node, list):
            return [plain(value) for value in node]
        if isinstance(node, bool) or node is None:
            return node
        if isinstance(node, str):
            return str(node)
        if isinstance(node, int):
            return int(node)
        if isinstance(node, float):
            return float(node)
        return node

    return plain(YAML(typ="rt").load(StringIO(text)))


def _same(left: Any, right: Any) -> bool:
    """Equal values of equal types (bool is not int, nan equals nan)."""
    if type(left) is not type(right):
        return False
    if isinstance(left, dict):
        return left.keys() == right.keys() and all(_same(left[k], right[k]) for k in left)
    if isinstance(left, list):
        return len(left) == len(right) and all(map(_same, left, right))
    if isinstance(left, float) and math.isnan(left):
        return math.isnan(right)
    return bool(left == right)


def test_scalars_mean_what_ruamel_reads() -> None:
    loaded = load_yaml_data(SCALARS)
    assert _same(loaded, _round_trip(SCALARS))
    assert loaded["a"] == "yes" and loaded["d"] == 10 and loaded["m"] == "1:30"


@pytest.mark.parametrize("name", list_tasks())
def test_shipped_tasks_load_as_with_ruamel(name: str) -> None:
    path = shipped_task_path(name)
    assert path is not None
    text = path.read_text(encoding="utf-8")
    assert _same(load_yaml_data(text), _round_trip(text))


def test_unusual_documents_take_pyyaml_constructor() -> None:
    text = "a: 2024-01-02\nb: !!str 12\nc: {<<: {d: 1}, e: 2}\n"
    assert load_yaml_data(text) == {
        "a": datetime.date(2024, 1, 2),
        "b": "12",
        "c": {"d": 1, "e": 2},
    }
    import yaml

    assert load_yaml_data(text) == yaml.load(text, Loader=TaskYamlLoader)


def test_duplicate_key_is_an_error_with_its_line() -> None:
    text = "title: x\ncomponents:\n  - id: a\n    acts: []\n    id: b\n"
    with pytest.raises(TaskFileError) as error:
        parse_task_text(text, file="t.yaml")
    assert error.value.line == 5
    assert "duplicate key 'id'" in str(error.value)


def test_lines_match_the_round_trip_loader_everywhere() -> None:
    path = shipped_task_path("mmse")
    assert path is not None
    text = path.read_text(encoding="utf-8")
    reference = LineMap(YAML(typ="rt").load(StringIO(text)))
    lines = SourceLineMap(text)
    paths: list[list[str | int]] = []

    def walk(node: Any, where: list[str | int]) -> None:
        paths.append(where)
        if isinstance(node, dict):
            for key, value in node.items():
                walk(value, [*where, key])
        elif isinstance(node, list):
            for index, value in enumerate(node):
                walk(value, [*where, index])

    walk(load_yaml_data(text), [])
    assert len(paths) > 400
    for where in [*paths, ["components", 999, "acts"], ["nowhere"], ["title", "xx"]]:
        assert lines.line_of(where) == reference.line_of(where), where


MINIMAL = """\
title: Two questions
components:
  - id: q1
    acts:
      - ask: Did you sleep well?
        answer:
          type: yes_no
  - id: q2
    acts:
      - ask: Are you in pain?
        answer:
          type: yes_no
"""


def test_a_clean_task_never_builds_the_line_tree() -> None:
    task, lines = parse_task_text(MINIMAL, file="t.yaml")
    assert isinstance(lines, SourceLineMap)
    assert check_task(task, lines=lines) == []
    assert not lines.composed
    assert lines.line_of(["components", 1, "acts", 0, "answer"]) == 11
    assert lines.composed


def _many_components(count: int, broken: str) -> str:
    parts = ["title: Many\ncomponents:\n"]
    for number in range(count):
        extra = broken if number == count - 1 else ""
        parts.append(
            f"  - id: c{number}\n    acts:\n      - ask: Question {number}?\n"
            f"        answer:\n          type: yes_no\n{extra}"
        )
    return "".join(parts)


def test_errors_in_a_thousand_components_keep_path_and_line(tmp_path: Path) -> None:
    schema_error = _many_components(1000, "          colour: red\n")
    with pytest.raises(TaskFileError) as error:
        parse_task_text(schema_error, file="big.yaml")
    assert error.value.yaml_path == "components[999].acts[0].answer.colour"
    assert error.value.line == 2 + 999 * 5 + 6

    check_error = _many_components(1000, "        behavior: dance\n")
    path = tmp_path / "big.yaml"
    path.write_text(check_error, encoding="utf-8")
    with pytest.raises(TaskFileError) as error:
        compile_task(path)
    assert error.value.yaml_path == "components[999].acts[0].behavior"
    assert error.value.line == 2 + 999 * 5 + 6
    assert f"{path}:{error.value.line}" in str(error.value)


def test_compile_of_a_clean_big_task_works(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(_many_components(300, ""), encoding="utf-8")
    compiled = compile_task(path)
    assert len(compiled.interaction.components) == 300
    assert compiled.act_by_id(f"{compiled.interaction.components[-1].name}.a1").id == "a1"
