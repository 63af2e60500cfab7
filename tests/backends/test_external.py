"""ExternalCommandPlanner against small fake planner programs."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import pytest
from backend_support import load_entry

from catalogue import load_catalogue
from hriplan.errors import HriplanError
from hriplan.planner.api import PlanStatus, PlanStep
from hriplan.planner.backends import ExternalCommandPlanner, get_planner
from hriplan.planner.validate import validate_plan

FAKES = Path(__file__).resolve().parent / "fake_planners"
VAULT_PLAN = (PlanStep("unlock", ("k1", "d1")), PlanStep("unlock", ("k2", "d2")))


def _fake(script: str, *rest: str) -> str:
    return " ".join([sys.executable, str(FAKES / script), "{domain}", "{problem}", *rest])


@pytest.fixture(scope="module")
def vault() -> tuple:
    entry = next(e for e in load_catalogue() if e.name == "vault/problem01")
    return load_entry(entry)


def test_metric_ff_style_stdout_is_parsed(vault: tuple) -> None:
    result = ExternalCommandPlanner(_fake("ff_style.py")).solve(*vault, timeout=30)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan == VAULT_PLAN
    assert validate_plan(*vault, result.plan).valid
    assert set(result.stats.times) == {"write", "search"}


def test_ipc_plan_file_is_read_when_the_template_names_it(vault: tuple) -> None:
    planner = get_planner("cmd", template=_fake("ipc_planfile.py", "{plan}"))
    result = planner.solve(*vault, timeout=30)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan == VAULT_PLAN


def test_the_last_numbered_plan_of_an_anytime_planner_wins(vault: tuple) -> None:
    result = ExternalCommandPlanner(_fake("ipc_planfile.py", "{plan}", "--anytime")).solve(*vault)
    assert result.status is PlanStatus.SOLVED
    assert result.plan == VAULT_PLAN


def test_garbage_output_is_an_error_not_a_plan(vault: tuple) -> None:
    result = ExternalCommandPlanner(_fake("garbage.py")).solve(*vault, timeout=30)
    assert result.status is PlanStatus.ERROR
    assert result.plan is None
    assert "no plan found" in result.message


def test_proven_unsolvable_output_is_recognised(vault: tuple) -> None:
    result = ExternalCommandPlanner(_fake("unsolvable.py")).solve(*vault, timeout=30)
    assert result.status is PlanStatus.UNSOLVABLE
    assert "proven unsolvable" in result.message


def test_non_zero_exit_is_an_error_with_its_status(vault: tuple) -> None:
    result = ExternalCommandPlanner(_fake("crash.py")).solve(*vault, timeout=30)
    assert result.status is PlanStatus.ERROR
    assert "status 7" in result.message and "out of memory" in result.message


def test_a_hanging_planner_and_its_children_are_killed_at_the_timeout(
    vault: tuple, tmp_path: Path
) -> None:
    pid_file = tmp_path / "child.pid"
    started = time.monotonic()
    result = ExternalCommandPlanner(_fake("hang.py", str(pid_file))).solve(*vault, timeout=1.5)
    elapsed = time.monotonic() - started
    assert result.status is PlanStatus.TIMEOUT
    assert elapsed < 10
    child = int(pid_file.read_text())
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        # a killed child may linger as a zombie of init for a moment
        if Path(f"/proc/{child}/stat").read_text().split()[2] == "Z":
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the planner's child process {child} survived the timeout")


def test_the_domain_and_problem_files_are_written_from_the_model() -> None:
    # ff_style.py refuses to answer unless both files are the vault domain and problem
    other = next(e for e in load_catalogue() if e.name == "parity/problem01")
    parity_domain, parity_problem = load_entry(other)
    result = ExternalCommandPlanner(_fake("ff_style.py")).solve(parity_domain, parity_problem)
    assert result.status is PlanStatus.ERROR
    assert "status 1" in result.message


def test_a_template_without_placeholders_is_rejected() -> None:
    with pytest.raises(HriplanError, match="lacks"):
        ExternalCommandPlanner("ff -o domain.pddl -f problem.pddl")
    with pytest.raises(HriplanError, match="needs a command template"):
        get_planner("cmd")


def test_paths_are_shell_quoted() -> None:
    planner = ExternalCommandPlanner("echo {domain} {problem} {plan}")
    command = planner.command_for(Path("/a b/d.pddl"), Path("/x/p.pddl"), Path("/x/plan"))
    assert command == "echo '/a b/d.pddl' /x/p.pddl /x/plan"


def test_temporary_files_are_removed(vault: tuple, tmp_path: Path) -> None:
    record = tmp_path / "where"
    template = f"dirname {{domain}} > {record}; " + _fake("ff_style.py")
    result = ExternalCommandPlanner(template).solve(*vault, timeout=30)
    assert result.status is PlanStatus.SOLVED
    assert not Path(record.read_text().strip()).exists()


def _enhsp_command() -> str | None:
    import shutil

    try:
        from up_enhsp.enhsp_planner import ENHSP_JAR
    except ImportError:
        return None
    if shutil.which("java") is None:
        return None
    return f"java -jar {ENHSP_JAR} -o {{domain}} -f {{problem}}"


@pytest.mark.slow  # two JVM starts
@pytest.mark.skipif(_enhsp_command() is None, reason="needs up-enhsp's jar and java")
def test_a_real_planner_program_enhsp_as_a_command(vault: tuple) -> None:
    command = _enhsp_command()
    assert command is not None
    result = ExternalCommandPlanner(command, name="enhsp-cmd").solve(*vault, timeout=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan is not None and validate_plan(*vault, result.plan).valid
    unsolvable = next(e for e in load_catalogue() if e.name == "vault/problem02-unsolvable")
    refused = ExternalCommandPlanner(command).solve(*load_entry(unsolvable), timeout=60)
    assert refused.status is PlanStatus.UNSOLVABLE
    assert "unsolvable" in refused.message.lower()
