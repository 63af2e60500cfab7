"""Any planner program, from a command template such as ``ff -o {domain} -f {problem}``.

The model is written to a temporary folder, the command runs in its own process group (all
of it is killed at the timeout), and the plan is read from ``{plan}`` when the template names
it, else from standard output, in IPC ``(a b c)`` or Metric-FF ``step N: A B C`` form.
"""

from __future__ import annotations

import contextlib
import os
import re
import shlex
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from hriplan.errors import HriplanError
from hriplan.pddl.model import Domain, Problem
from hriplan.planner.api import Plan, PlanResult, PlanStats, PlanStatus

__all__ = ["UNSOLVABLE_PATTERNS", "ExternalCommandPlanner"]

# What planners print when they prove (or give up proving) that no plan exists.
UNSOLVABLE_PATTERNS: tuple[re.Pattern[str], ...] = tuple(
    re.compile(pattern, re.IGNORECASE)
    for pattern in (
        r"problem proven unsolvable",  # Metric-FF, FF
        r"goal can be simplified to FALSE",  # FF
        r"problem (detected as )?unsolvable",  # ENHSP, generic
        r"completely explored state space -- no solution",  # Fast Downward
        r"search stopped without finding a solution",  # Fast Downward
        r"no solution exists",
        r"\bunsolvable\b.*proven|proven\b.*\bunsolvable",
    )
)
_EMPTY_PLAN_PATTERNS = (re.compile(r"goal can be simplified to TRUE", re.IGNORECASE),)
_PLACEHOLDERS = ("{domain}", "{problem}", "{plan}")


class ExternalCommandPlanner:
    """Runs ``template`` with ``{domain}``, ``{problem}`` (and optionally ``{plan}``) filled in.

    The command goes through ``/bin/sh -c`` so pipes and environment variables work; the
    file paths are shell-quoted. It runs in the caller's working directory, so relative paths
    in the template work. ``keep_files`` leaves the temporary folder in place.
    """

    def __init__(self, template: str, name: str = "cmd", keep_files: bool = False) -> None:
        if "{domain}" not in template or "{problem}" not in template:
            raise HriplanError(
                f"planner command template {template!r} lacks {{domain}} or {{problem}}",
                hint="e.g. 'ff -o {domain} -f {problem}' or 'planner {domain} {problem} {plan}'",
            )
        self.template = template
        self.name = name
        self.keep_files = keep_files

    def command_for(self, domain_path: Path, problem_path: Path, plan_path: Path) -> str:
        """The shell command with the placeholders replaced by quoted paths."""
        values = {
            "{domain}": shlex.quote(str(domain_path)),
            "{problem}": shlex.quote(str(problem_path)),
            "{plan}": shlex.quote(str(plan_path)),
        }
        return re.sub("|".join(map(re.escape, _PLACEHOLDERS)), lambda m: values[m[0]],
                      self.template)

    def solve(
        self, domain: Domain, problem: Problem, timeout: float | None = None
    ) -> PlanResult:
        """Write the files, run the command, parse its plan; never raises for an outcome."""
        from hriplan.pddl.writer import write_domain, write_problem

        started = time.perf_counter()
        folder = Path(tempfile.mkdtemp(prefix="hriplan-cmd-"))
        domain_path = folder / "domain.pddl"
        problem_path = folder / "problem.pddl"
        plan_path = folder / "plan.txt"
        domain_path.write_text(write_domain(domain), encoding="utf-8")
        problem_path.write_text(write_problem(problem), encoding="utf-8")
        written = time.perf_counter()
        try:
            result = self._run(domain_path, problem_path, plan_path, timeout)
        finally:
            if not self.keep_files:
                shutil.rmtree(folder, ignore_errors=True)
        status, plan, message = result
        finished = time.perf_counter()
        stats = PlanStats(times={"write": written - started, "search": finished - written})
        return PlanResult(status, plan, stats, planner=self.name, message=message)

    def _run(
        self, domain_path: Path, problem_path: Path, plan_path: Path, timeout: float | None
    ) -> tuple[PlanStatus, Plan | None, str]:
        command = self.command_for(domain_path, problem_path, plan_path)
        try:
            process = subprocess.Popen(
                ["/bin/sh", "-c", command],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                stdin=subprocess.DEVNULL,
                text=True,
                errors="replace",
                start_new_session=True,  # its own process group, so a timeout kills it all
            )
        except OSError as error:
            return PlanStatus.ERROR, None, f"cannot run {command!r}: {error}"
        try:
            stdout, stderr = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(process)
            process.communicate()
            return PlanStatus.TIMEOUT, None, f"{command!r} timed out after {timeout:g} s"
        finally:
            if process.poll() is None:  # interrupted from outside: leave nothing behind
                _kill_group(process)
        return self._interpret(process.returncode, stdout, stderr, plan_path, command)

    def _interpret(
        self, returncode: int, stdout: str, stderr: str, plan_path: Path, command: str
    ) -> tuple[PlanStatus, Plan | None, str]:
        from hriplan.planner.planfile import parse_plan_text

        output = f"{stdout}\n{stderr}"
        for line in output.splitlines():
            if any(p.search(line) for p in UNSOLVABLE_PATTERNS):
                return PlanStatus.UNSOLVABLE, None, line.strip()[:300]
        if returncode != 0:
            return (PlanStatus.ERROR, None,
                    f"{command!r} exited with status {returncode}: {_last_line(output)}")
        plan_file = _plan_file(plan_path) if "{plan}" in self.template else None
        source, text = (str(plan_file), plan_file.read_text(errors="replace")) if plan_file else (
            "planner output", stdout)
        try:
            plan = parse_plan_text(text, source, lenient=plan_file is None)
        except HriplanError as error:
            return PlanStatus.ERROR, None, f"cannot read the plan in {source}: {error}"
        if not plan and not any(p.search(output) for p in _EMPTY_PLAN_PATTERNS):
            return PlanStatus.ERROR, None, f"no plan found in {source}: {_last_line(output)}"
        return PlanStatus.SOLVED, plan, ""


def _plan_file(plan_path: Path) -> Path | None:
    """The plan file, or the last of ``plan.1``, ``plan.2``… that anytime planners write."""
    if plan_path.is_file() and plan_path.stat().st_size > 0:
        return plan_path
    numbered = []
    for candidate in plan_path.parent.glob(plan_path.name + ".*"):
        suffix = candidate.name[len(plan_path.name) + 1:]
        if suffix.isdigit():
            numbered.append((int(suffix), candidate))
    return max(numbered)[1] if numbered else None


def _kill_group(process: subprocess.Popen[str]) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1][:300] if lines else "(no output)"
