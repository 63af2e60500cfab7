"""Plan text in IPC and Metric-FF formats -> plan steps; garbage names its line."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from hriplan.errors import PlanFormatError
from hriplan.planner.api import PlanStep, format_plan
from hriplan.planner.planfile import load_plan, parse_plan_text


def test_ipc_lines_with_comments_and_blank_lines() -> None:
    text = "; a plan\n(Drive T1 A B)\n\n(load k1 t1 b) ; inline comment\n(noop)\n; cost = 3\n"
    assert parse_plan_text(text) == (
        PlanStep("drive", ("t1", "a", "b")),
        PlanStep("load", ("k1", "t1", "b")),
        PlanStep("noop"),
    )


def test_timestamps_step_numbers_and_durations() -> None:
    text = "0.000: (a b)  [1.0]\n1.001:(c)\n 2: ( d e f )\n"
    assert parse_plan_text(text) == (
        PlanStep("a", ("b",)),
        PlanStep("c"),
        PlanStep("d", ("e", "f")),
    )


def test_metric_ff_output_block() -> None:
    output = """
ff: parsing domain file
ff: found legal plan as follows

step    0: LOAD K1 T1 A
        1: DRIVE T1 A B
        2: UNLOAD K1 T1 B


time spent:    0.00 seconds instantiating 12 easy, 0 hard action templates
"""
    assert parse_plan_text(output) == (
        PlanStep("load", ("k1", "t1", "a")),
        PlanStep("drive", ("t1", "a", "b")),
        PlanStep("unload", ("k1", "t1", "b")),
    )


def test_metric_ff_numbers_must_count_up() -> None:
    with pytest.raises(PlanFormatError) as caught:
        parse_plan_text("step    0: A\n        2: B\n", source="ff.out")
    assert caught.value.line == 2
    assert "step number 2 where 1 was expected" in str(caught.value)
    assert str(caught.value).startswith("ff.out:2:")


@pytest.mark.parametrize(
    ("text", "line", "column"),
    [
        ("(a b)\nfoo bar\n", 2, 1),
        ("(a b)\n  (c (d))\n", 2, 3),
        ("(a b\n", 1, 1),
        ("\n\n   )\n", 3, 4),
        ("(a b) (c d)\n", 1, 1),
    ],
)
def test_garbage_names_the_line(text: str, line: int, column: int) -> None:
    with pytest.raises(PlanFormatError) as caught:
        parse_plan_text(text, source="plan.txt")
    assert (caught.value.line, caught.value.column) == (line, column)
    assert str(caught.value).startswith(f"plan.txt:{line}:{column}: cannot read a plan step")


def test_lenient_skips_unrecognised_lines() -> None:
    assert parse_plan_text("found plan:\n(a b)\ncost 1\n", lenient=True) == (PlanStep("a", ("b",)),)


def test_round_trip_with_format_plan_and_file(tmp_path: Path) -> None:
    plan = (PlanStep("drive", ("t1", "a", "b")), PlanStep("wait"))
    path = tmp_path / "plan.txt"
    path.write_text(format_plan(plan))
    assert load_plan(path) == plan
    with pytest.raises(PlanFormatError, match="cannot read the plan file"):
        load_plan(tmp_path / "missing.txt")


def test_empty_plan() -> None:
    assert parse_plan_text("; nothing to do\n") == ()


def test_random_text_raises_only_plan_format_errors() -> None:
    rng = random.Random(7)
    alphabet = "()[]:;. \t\n0123456789abcXYZ-step"
    seeds = ["(a b)\n(c d)\n", "0.000: (a b) [1]\n", "step    0: A B\n        1: C\n"]
    for _ in range(2000):
        base = rng.choice(seeds)
        chars = list(base)
        for _ in range(rng.randint(1, 4)):
            position = rng.randrange(len(chars) + 1)
            if chars and rng.random() < 0.5:
                del chars[min(position, len(chars) - 1)]
            else:
                chars.insert(position, rng.choice(alphabet))
        text = "".join(chars)
        try:
            steps = parse_plan_text(text, source="fuzz.txt")
        except PlanFormatError as error:
            assert str(error).startswith("fuzz.txt:")
            continue
        assert all(step.name and step.name == step.name.lower() for step in steps)


def test_metric_ff_full_output_with_cost_and_search_trace() -> None:
    output = """
ff: search configuration is Enforced Hill-Climbing, then A*epsilon with weight 5.
Metric is ((1.00*[RF0](MISSION-LENGTH)) - () + 0.00)

Cueing down from goal distance:    2 into depth [1]
                                   1            [1]
                                   0

ff: found legal plan as follows
step    0: TAKE_IMAGE REGION_1
        1: GO_TO REGION_1 BASE_3
plan cost: 4101.064941

time spent:    0.00 seconds instantiating 90 easy, 0 hard action templates
               0.00 seconds total time
"""
    assert parse_plan_text(output) == (
        PlanStep("take_image", ("region_1",)),
        PlanStep("go_to", ("region_1", "base_3")),
    )
