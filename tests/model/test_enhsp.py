"""The general domain stays planner-agnostic: ENHSP (through unified-planning) solves it.

ENHSP's default ("internal") grounding does not finish on the domain's wider actions within
minutes; its naive grounding takes seconds, so the tests run it with ``-gro naive``.
"""

from __future__ import annotations

import shutil

import pytest

from hriplan.model import compile_task, list_tasks
from hriplan.planner.validate import validate_plan

pytest.importorskip("up_enhsp")
pytestmark = pytest.mark.skipif(shutil.which("java") is None, reason="ENHSP needs Java 17")

ENHSP_PARAMS = {"params": "-h hadd -s gbfs -gro naive"}


def _solve_with_enhsp(name: str) -> None:
    from hriplan.planner.backends.unified import UnifiedPlanningPlanner

    compiled = compile_task(name)
    result = UnifiedPlanningPlanner("enhsp", params=ENHSP_PARAMS).solve(
        compiled.domain, compiled.problem, timeout=240
    )
    assert result.solved, result.message
    assert result.plan is not None
    report = validate_plan(compiled.domain, compiled.problem, result.plan)
    assert report.valid, str(report)
    assert result.plan[0].name == "configure-interaction"
    assert result.plan[-1].name == "finish-interaction-ok"


def test_enhsp_solves_get_up_and_go() -> None:
    _solve_with_enhsp("getupgo")


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in list_tasks() if n != "getupgo"])
def test_enhsp_solves_every_shipped_task(name: str) -> None:
    _solve_with_enhsp(name)
