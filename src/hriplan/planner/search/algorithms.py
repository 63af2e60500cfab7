"""The search algorithms by name (as pyperplan's ``SEARCHES``), and the default portfolio.

Every algorithm takes a ground task and returns a :class:`SearchResult`; UNSOLVABLE is only
returned when it is proved: the goal is unreachable in the relaxation of the initial state,
or best-first search exhausted the reachable space.
"""

from __future__ import annotations

from typing import Protocol

from hriplan.errors import PlanningError
from hriplan.planner.heuristic import RelaxedPlanHeuristic
from hriplan.planner.search.common import (
    SearchContext,
    SearchOutcome,
    SearchResult,
    SearchStalled,
    SearchTimeout,
)
from hriplan.planner.search.elimination import eliminate_actions
from hriplan.planner.search.evaluators import Evaluator, RelaxedPlanEvaluator
from hriplan.planner.search.hill_climbing import CLIMB_BUDGET, HillClimbing, climb_budget_for
from hriplan.planner.search.lazy_gbfs import lazy_gbfs
from hriplan.planner.search.open_lists import NoveltyOpenList, OpenList
from hriplan.planner.task import GroundTask

RETRY_BUDGET = CLIMB_BUDGET // 5
"""Of what is left of hill climbing's budget, what its retry (all actions, no lookahead)
may use."""
STALL_EXPANSIONS = 5000
"""Expansions in a row without a new best value after which the default search's greedy
best-first phase gives way to weighted A* (:func:`search`). The longest such stretch of a
greedy search that then solved its task, over the visible and extra sets: 1878 (driverlog
instance-14)."""
DEPTH_WEIGHT = 5.0
"""Weighted A*'s w (f = g + w·h) after a stall: Metric-FF's weight for its best-first
search."""


class SearchAlgorithm(Protocol):
    def __call__(
        self,
        task: GroundTask,
        *,
        deadline: float | None = None,
        heuristic: RelaxedPlanHeuristic | None = None,
    ) -> SearchResult: ...


def search(
    task: GroundTask,
    *,
    deadline: float | None = None,
    heuristic: RelaxedPlanHeuristic | None = None,
) -> SearchResult:
    """Enforced hill climbing, then lazy GBFS (the default, FF and Metric-FF's order).

    Hill climbing runs first: it evaluates the heuristic only where a choice is to be
    made, so a task solved by forced moves alone never builds it. If it gets stuck, the
    initial state is checked for a relaxed dead end (UNSOLVABLE), hill climbing is retried
    without the lookahead and with all applicable actions when the helpful ones lead
    nowhere, and finally a complete lazy GBFS from the initial state decides; its plan is
    shortened by action elimination. A GBFS that makes no progress for
    :data:`STALL_EXPANSIONS` expansions gives way to weighted A* over the same lists
    (phase ``wastar``), which is complete too.
    """
    context = SearchContext(task, deadline, heuristic)
    try:
        if task.is_goal(task.init):
            return context.result(SearchOutcome.SOLVED, [], "init")
        budget = climb_budget_for(len(task.actions))
        climbing = HillClimbing(context, climb_budget=budget)
        plan = climbing.climb(lookahead=True, helpful_only=True)
        if plan is not None:
            return context.result(SearchOutcome.SOLVED, plan, "ehc")
        if context.evaluate(task.init).dead_end:
            return context.result(SearchOutcome.UNSOLVABLE, None, "relaxation")
        # the retry branches over every applicable action on a plateau: it gets a
        # smaller share of the budget before best-first search takes over
        climbing.climb_budget = min(climbing.climb_budget, RETRY_BUDGET, budget // 5)
        plan = climbing.climb(lookahead=False, helpful_only=False)
        if plan is not None:
            return context.result(SearchOutcome.SOLVED, plan, "ehc")
        context.check_resources()
        try:
            return _best_first(context, None, stall_after=STALL_EXPANSIONS)
        except SearchStalled:
            # a plateau greedy search cannot leave: the same lists ordered by
            # f = g + w·h (the evaluations made so far are cached in the context)
            return _best_first(context, None, depth_weight=DEPTH_WEIGHT, phase="wastar")
    except SearchTimeout:
        return context.result(SearchOutcome.TIMEOUT, None, "")


def lazy_gbfs_search(
    task: GroundTask,
    *,
    deadline: float | None = None,
    heuristic: RelaxedPlanHeuristic | None = None,
) -> SearchResult:
    """Lazy GBFS alone, with the relaxed-plan and (when there are any) landmark lists."""
    return _best_first_search(task, deadline, heuristic, landmarks=True)


def lazy_gbfs_ff_search(
    task: GroundTask,
    *,
    deadline: float | None = None,
    heuristic: RelaxedPlanHeuristic | None = None,
) -> SearchResult:
    """Lazy GBFS alone with the relaxed-plan lists only (no landmark count)."""
    return _best_first_search(task, deadline, heuristic, landmarks=False)


def _best_first_search(
    task: GroundTask,
    deadline: float | None,
    heuristic: RelaxedPlanHeuristic | None,
    *,
    landmarks: bool,
) -> SearchResult:
    context = SearchContext(task, deadline, heuristic)
    try:
        if task.is_goal(task.init):
            return context.result(SearchOutcome.SOLVED, [], "init")
        if context.evaluate(task.init).dead_end:
            return context.result(SearchOutcome.UNSOLVABLE, None, "relaxation")
        context.check_resources()
        if landmarks:
            return _best_first(context, None)
        evaluators: list[Evaluator] = [RelaxedPlanEvaluator(context)]
        lists: list[OpenList] = [NoveltyOpenList(0), NoveltyOpenList(0, preferred_by=(0,))]
        return _best_first(context, (evaluators, lists))
    except SearchTimeout:
        return context.result(SearchOutcome.TIMEOUT, None, "")


def _best_first(
    context: SearchContext,
    configuration: tuple[list[Evaluator], list[OpenList]] | None,
    *,
    stall_after: int = 0,
    depth_weight: float = 0.0,
    phase: str = "gbfs",
) -> SearchResult:
    plan = lazy_gbfs(context, configuration, stall_after=stall_after, depth_weight=depth_weight)
    if plan is None:
        return context.result(SearchOutcome.UNSOLVABLE, None, phase)
    # best-first search on a plateau wanders: drop the detours
    return context.result(
        SearchOutcome.SOLVED, eliminate_actions(context.task, plan, context.deadline), phase
    )


SEARCHES: dict[str, SearchAlgorithm] = {
    "ehc-gbfs": search,
    "lazy-gbfs": lazy_gbfs_search,
    "lazy-gbfs-ff": lazy_gbfs_ff_search,
}
"""The search algorithms by name; ``ehc-gbfs`` is the default."""

DEFAULT_SEARCH = "ehc-gbfs"


def search_algorithm(name: str) -> SearchAlgorithm:
    """The algorithm called ``name`` in :data:`SEARCHES`."""
    found = SEARCHES.get(name)
    if found is None:
        raise PlanningError(
            f"no search algorithm called {name!r}",
            hint=f"use one of: {', '.join(SEARCHES)}",
        )
    return found
