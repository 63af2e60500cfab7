"""Search: enforced hill climbing with helpful actions, then lazy greedy best-first search.

The parts, as in pyperplan and Fast Downward:

* :mod:`~hriplan.planner.search.algorithms`: the algorithms by name (:data:`SEARCHES`) and
  the default, :func:`search`: EHC (:mod:`~hriplan.planner.search.hill_climbing`, FF and
  Metric-FF's), then, if it gets stuck, a complete lazy GBFS
  (:mod:`~hriplan.planner.search.lazy_gbfs`) whose plan is shortened by action elimination
  (:mod:`~hriplan.planner.search.elimination`), and weighted A* over the same lists when
  that GBFS stalls;
* :mod:`~hriplan.planner.search.evaluators`: the relaxed-plan heuristic and LAMA's landmark
  count behind one small :class:`Evaluator` protocol;
* :mod:`~hriplan.planner.search.open_lists`: novelty-first open lists behind an
  :class:`OpenList` protocol, popped in turn by an alternation with boosted preferred lists;
* :mod:`~hriplan.planner.search.common`: the result, the deadline and the counters and
  cached evaluations one search shares (:class:`SearchContext`).

Every ordering is by integers (action indices, insertion counters, fact bit masks), so the
same task always gives the same plan, whatever ``PYTHONHASHSEED``. The modules are
compiled with mypyc when built (see :mod:`hriplan.planner.native`).
"""

from __future__ import annotations

from hriplan.planner.search.algorithms import (
    DEFAULT_SEARCH,
    SEARCHES,
    SearchAlgorithm,
    lazy_gbfs_ff_search,
    lazy_gbfs_search,
    search,
    search_algorithm,
)
from hriplan.planner.search.common import (
    SearchContext,
    SearchOutcome,
    SearchResult,
    SearchStalled,
    SearchTimeout,
    heuristic_for,
)
from hriplan.planner.search.elimination import eliminate_actions
from hriplan.planner.search.evaluators import (
    Evaluator,
    LandmarkCountEvaluator,
    RelaxedPlanEvaluator,
)
from hriplan.planner.search.hill_climbing import HillClimbing
from hriplan.planner.search.lazy_gbfs import lama_configuration, lazy_gbfs
from hriplan.planner.search.open_lists import (
    AlternationOpenList,
    NoveltyOpenList,
    NoveltyTable,
    OpenList,
)

__all__ = [
    "DEFAULT_SEARCH",
    "SEARCHES",
    "AlternationOpenList",
    "Evaluator",
    "HillClimbing",
    "LandmarkCountEvaluator",
    "NoveltyOpenList",
    "NoveltyTable",
    "OpenList",
    "RelaxedPlanEvaluator",
    "SearchAlgorithm",
    "SearchContext",
    "SearchOutcome",
    "SearchResult",
    "SearchStalled",
    "SearchTimeout",
    "eliminate_actions",
    "heuristic_for",
    "lama_configuration",
    "lazy_gbfs",
    "lazy_gbfs_ff_search",
    "lazy_gbfs_search",
    "search",
    "search_algorithm",
]
