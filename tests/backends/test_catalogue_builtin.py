"""The built-in planner on every catalogue problem, each plan checked by two validators."""

from __future__ import annotations

import pytest
from backend_support import load_entry

from catalogue import CatalogueEntry, load_catalogue
from hriplan.planner.api import PlanStatus
from hriplan.planner.backends import get_planner, validate_with_unified_planning
from hriplan.planner.validate import validate_plan

pytest.importorskip("hriplan.planner.builtin")

CATALOGUE = load_catalogue()


def test_the_catalogue_covers_what_it_promises() -> None:
    features = {feature for entry in CATALOGUE for feature in entry.features}
    for needed in ("counters", "conditional-effects", "forall-effects", "disjunctive",
                   "existential", "universal", "equality", "action-costs", "metric",
                   "scale-up", "scale-down", "hri-control-flow", "numerically-unreachable",
                   "logically-unreachable", "relaxed-solvable", "empty-plan", "either"):
        assert needed in features, needed
    assert sum(not entry.solvable for entry in CATALOGUE) >= 8


@pytest.mark.parametrize("entry", CATALOGUE, ids=[entry.name for entry in CATALOGUE])
def test_builtin_matches_the_manifest(entry: CatalogueEntry) -> None:
    domain, problem = load_entry(entry)
    result = get_planner("builtin").solve(domain, problem, timeout=60)
    if not entry.solvable:
        assert result.status is PlanStatus.UNSOLVABLE, result.message
        return
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan is not None
    report = validate_plan(domain, problem, result.plan)
    assert report.valid, str(report)
    assert validate_with_unified_planning(domain, problem, result.plan)
    if entry.shortest_plan_length is not None:
        assert len(result.plan) >= entry.shortest_plan_length
