"""The error hierarchy prints one readable block with location, context and hint."""

from __future__ import annotations

from hriplan.errors import HriplanError, PddlSyntaxError, TaskFileError


def test_location_context_and_hint_are_printed() -> None:
    error = PddlSyntaxError(
        "unbalanced parenthesis",
        file="d.pddl",
        line=3,
        column=7,
        context="(:action move)",
        hint="close the '(' opened at 2:1",
    )
    assert str(error) == (
        "d.pddl:3:7: unbalanced parenthesis\n"
        "  in (:action move)\n"
        "  hint: close the '(' opened at 2:1"
    )
    assert isinstance(error, HriplanError)


def test_message_without_location_is_plain() -> None:
    assert str(HriplanError("boom")) == "boom"


def test_task_file_error_names_the_yaml_path() -> None:
    error = TaskFileError("unknown act", yaml_path="components[2].acts[0]", file="t.yaml", line=12)
    assert str(error).startswith("t.yaml:12: unknown act [at components[2].acts[0]]")


def test_cli_usage_error_prints_no_traceback() -> None:
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", "no-such-command"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert "No such command" in result.stderr
    assert "Traceback" not in result.stderr
