"""``hriplan plan`` and ``hriplan validate`` through the real entry point ``main()``.

Most tests call ``main()`` in-process (same error handling, no interpreter start-up); the
malformed-file test runs a real subprocess to see exactly what a user sees.
"""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
from pathlib import Path
from unittest import mock

import pytest

from hriplan.cli.main import main
from hriplan.pddl import load_domain, load_problem
from hriplan.planner.api import PlanStatus
from hriplan.planner.planfile import parse_plan_text
from hriplan.planner.validate import validate_plan

CATALOGUE = Path(__file__).resolve().parents[1] / "catalogue"
VAULT = CATALOGUE / "vault"
VAULT_FILES = [str(VAULT / "domain.pddl"), str(VAULT / "problem01.pddl")]


def hriplan_process(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "hriplan.cli.main", *args],
        capture_output=True, text=True, timeout=timeout, check=False,
    )


def hriplan(*args: str) -> subprocess.CompletedProcess[str]:
    """Run ``hriplan ARGS`` in this process through ``main()``; capture exit code and output."""
    out, err = io.StringIO(), io.StringIO()
    code = 0
    with (
        mock.patch.object(sys, "argv", ["hriplan", *args]),
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
    ):
        try:
            main()
        except SystemExit as done:
            code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    return subprocess.CompletedProcess(list(args), code, out.getvalue(), err.getvalue())


def test_plan_prints_an_ipc_plan_on_stdout_and_phase_times_on_stderr(tmp_path: Path) -> None:
    plan_file = tmp_path / "plan.txt"
    run = hriplan("plan", *VAULT_FILES, "-o", str(plan_file))
    assert run.returncode == 0, run.stderr
    assert all(re.fullmatch(r"\([a-z0-9_-]+( [a-z0-9_-]+)*\)", line)
               for line in run.stdout.splitlines())
    plan = parse_plan_text(run.stdout)
    domain = load_domain(VAULT_FILES[0])
    assert validate_plan(domain, load_problem(VAULT_FILES[1], domain), plan).valid
    for phase in ("parse", "ground", "search"):
        assert re.search(rf"\b{phase} \d+\.\d ms", run.stderr), run.stderr
    assert plan_file.read_text() == run.stdout

    checked = hriplan("validate", *VAULT_FILES, str(plan_file))
    assert checked.returncode == 0
    assert "valid plan of 2 steps" in checked.stdout


def test_exit_codes_follow_the_plan_status(tmp_path: Path) -> None:
    unsolvable = hriplan("plan", VAULT_FILES[0], str(VAULT / "problem02-unsolvable.pddl"))
    assert unsolvable.returncode == PlanStatus.UNSOLVABLE.exit_code == 3
    assert unsolvable.stdout == ""
    assert "no plan (unsolvable)" in unsolvable.stderr

    hang = f"{sys.executable} -c 'import time; time.sleep(60)' {{domain}} {{problem}}"
    timed_out = hriplan("plan", *VAULT_FILES, "--planner-cmd", hang, "--timeout", "1")
    assert timed_out.returncode == PlanStatus.TIMEOUT.exit_code == 4
    assert "timed out" in timed_out.stderr

    unknown = hriplan("plan", *VAULT_FILES, "--planner", "metric-ff")
    assert unknown.returncode == 2
    assert "unknown planner 'metric-ff'" in unknown.stderr
    assert "Traceback" not in unknown.stderr


def test_validate_names_the_failing_step_and_the_unmet_condition(tmp_path: Path) -> None:
    plan_file = tmp_path / "bad.plan"
    plan_file.write_text("(unlock k1 d2)\n(unlock k1 d1)\n")
    run = hriplan("validate", *VAULT_FILES, str(plan_file))
    assert run.returncode == 1
    assert "step 2 of 2 (unlock k1 d1)" in run.stderr
    assert "(have k1)" in run.stderr


def test_a_malformed_domain_gives_file_line_col_and_no_traceback(tmp_path: Path) -> None:
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (domain broken)\n  (:predicates (p ?x)\n  (:action a\n")
    run = hriplan_process("plan", str(broken), VAULT_FILES[1])
    assert run.returncode == 2
    assert re.search(rf"{re.escape(str(broken))}:\d+:\d+: ", run.stderr), run.stderr
    assert "Traceback" not in run.stderr
    assert run.stdout == ""


def test_a_malformed_plan_file_gives_file_line_col(tmp_path: Path) -> None:
    plan_file = tmp_path / "garbled.plan"
    plan_file.write_text("(unlock k1 d1)\nunlock k2 d2)\n")
    run = hriplan("validate", *VAULT_FILES, str(plan_file))
    assert run.returncode == 2
    assert f"{plan_file}:2:1: " in run.stderr
    assert "Traceback" not in run.stderr


def test_help_documents_the_exit_codes() -> None:
    run = hriplan("plan", "--help")
    assert run.returncode == 0
    text = " ".join(run.stdout.split())
    for code in ("0 solved", "2 error", "3 unsolvable", "4 timeout", "5 unsupported"):
        assert code in text


@pytest.mark.slow  # importing unified-planning in a fresh process takes seconds
def test_plan_through_kairos() -> None:
    pytest.importorskip("up_kairos")
    run = hriplan("plan", *VAULT_FILES, "--planner", "kairos")
    assert run.returncode == 0, run.stderr
    assert parse_plan_text(run.stdout)
    assert "kairos: solved" in run.stderr


def test_missing_files_or_both_inputs_are_usage_errors() -> None:
    run = hriplan("plan", VAULT_FILES[0])
    assert run.returncode == 2
    assert "needs DOMAIN and PROBLEM" in run.stderr
    both = hriplan("plan", *VAULT_FILES, "--task", "barthel")
    assert both.returncode == 2
    assert "not both" in both.stderr


def _compile_task_available() -> bool:
    import hriplan.model

    return hasattr(hriplan.model, "compile_task")


@pytest.mark.skipif(not _compile_task_available(), reason="no compile_task yet")
def test_plan_a_shipped_task_with_explanations() -> None:
    run = hriplan("plan", "--task", "barthel", "--explain")
    assert run.returncode == 0, run.stderr
    plan = parse_plan_text(run.stdout)
    assert len(plan) > 20
    assert "compile" in run.stderr


def test_an_external_planners_invalid_plan_is_refused() -> None:
    fake = Path(__file__).resolve().parents[1] / "backends" / "fake_planners" / "wrong_plan.py"
    run = hriplan("plan", *VAULT_FILES, "--planner-cmd",
                  f"{sys.executable} {fake} {{domain}} {{problem}}")
    assert run.returncode == PlanStatus.ERROR.exit_code
    assert "invalid plan" in run.stderr and "(have k1)" in run.stderr
    assert run.stdout == ""
