"""Extra public numeric instances (``tests/ipc_extra``): solved, with a plan our validator accepts.

These are instances of the visible IPC set's domains that the planner was not tuned on. The
ones taking more than ~5 s on a shared 2-core machine are marked slow (run with ``-m slow``).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import TESTS_DIR, load_pair

from hriplan.planner.api import PlanStatus
from hriplan.planner.builtin import BuiltinPlanner
from hriplan.planner.validate import validate_plan

EXTRA_DIR = TESTS_DIR / "ipc_extra"

# > 5 s here (compiled or pure Python)
_SLOW = {
    "depots/pfile5",
    "depots/pfile6",
    "depots/pfile9",
    "depots/pfile11",
    "depots/pfile12",
    "depots/pfile14",
    "depots/pfile15",
    "depots/pfile18",
    "depots/pfile19",
    "depots/pfile20",
    "driverlog/instance-14",
    "mprime/pfile10",
    "sugar/pfile02",
    "sugar/pfile05",
    "sugar/pfile20",
}
# not solved within the timeout yet; a known gap, not a skip
_OPEN: dict[str, str] = {}


def _instances() -> list[tuple[str, Path, Path]]:
    """``<folder>/<name>.pddl`` with ``<folder>/domain.pddl``, or with its own domain
    ``<folder>/<name>-domain.pddl`` when there is one (plotting: one domain per grid)."""
    found = []
    for domain_dir in sorted(p for p in EXTRA_DIR.iterdir() if p.is_dir()):
        for problem in sorted(domain_dir.glob("*.pddl")):
            if problem.name == "domain.pddl" or problem.name.endswith("-domain.pddl"):
                continue
            own = problem.with_name(f"{problem.stem}-domain.pddl")
            domain = own if own.is_file() else domain_dir / "domain.pddl"
            found.append((f"{domain_dir.name}/{problem.stem}", domain, problem))
    return found


def _marks(name: str) -> list[pytest.MarkDecorator]:
    marks = [pytest.mark.slow] if name in _SLOW else []
    if name in _OPEN:
        marks.append(
            pytest.mark.xfail(
                strict=False, reason=f"{_OPEN[name]}; see tests/ipc_extra/README.md"
            )
        )
    return marks


INSTANCES = [pytest.param(*item, marks=_marks(item[0]), id=item[0]) for item in _instances()]


@pytest.mark.parametrize("name,domain_path,problem_path", INSTANCES)
def test_extra_instance_is_solved_with_a_valid_plan(
    name: str, domain_path: Path, problem_path: Path
) -> None:
    domain, problem = load_pair(domain_path, problem_path)
    result = BuiltinPlanner().solve(domain, problem, timeout=120)
    assert result.status is PlanStatus.SOLVED, f"{name}: {result.message}"
    assert result.plan is not None
    report = validate_plan(domain, problem, result.plan)
    assert report.valid, f"{name}: {report}"


def test_extra_set_covers_several_domains() -> None:
    assert len({name.split("/")[0] for name, _, _ in _instances()}) >= 5
