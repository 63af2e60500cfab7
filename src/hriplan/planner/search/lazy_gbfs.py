"""Complete greedy best-first search with deferred evaluation (Fast Downward's lazy search).

A successor is queued with its parent's value and only evaluated when popped, so a state
with many applicable actions costs one evaluation instead of one per successor; duplicates
are detected. Which evaluators and open lists it uses is a configuration
(:func:`lama_configuration` by default), as in Fast Downward.
"""

from __future__ import annotations

from collections.abc import Sequence

from hriplan.planner.heuristic import INFINITY
from hriplan.planner.landmarks import landmarks_for
from hriplan.planner.search.common import SearchContext, SearchStalled, path_to
from hriplan.planner.search.evaluators import (
    Evaluator,
    LandmarkCountEvaluator,
    RelaxedPlanEvaluator,
)
from hriplan.planner.search.open_lists import (
    AlternationOpenList,
    NoveltyOpenList,
    NoveltyTable,
    OpenEntry,
    OpenList,
)
from hriplan.planner.task import State

RELEASE_SECONDS = 3e-7
"""Time to free one queued successor of lazy GBFS (its open-list entries): a search that
times out stops this much earlier per successor queued, so that unwinding its open lists
(millions of entries after a minute) still ends by the deadline."""

_NO_ACTIONS: frozenset[int] = frozenset()


def lama_configuration(context: SearchContext) -> tuple[list[Evaluator], list[OpenList]]:
    """The relaxed-plan heuristic with two open lists (all successors; those through its
    helpful actions) and, when the task has fact landmarks (:mod:`hriplan.planner.landmarks`),
    LAMA's landmark count with two more (all successors; preferred ones: the helpful
    actions and those achieving a landmark that would be accepted or is required again).

    On blocks-world plateaus (depots) the landmark count still goes down when a crate is
    cleared or lifted on the way to its place, where the relaxed plan's length does not
    (depots pfile6: unsolved after more than 90000 evaluations without, 13409 with);
    novelty alone on depots: pfile9 13012 -> 7349 evaluations, pfile12 10411 -> 2872."""
    evaluators: list[Evaluator] = [RelaxedPlanEvaluator(context)]
    lists: list[OpenList] = [NoveltyOpenList(0), NoveltyOpenList(0, preferred_by=(0,))]
    landmarks = landmarks_for(context.task)
    if landmarks is not None:
        evaluators.append(LandmarkCountEvaluator(context, landmarks))
        lists += [NoveltyOpenList(1), NoveltyOpenList(1, preferred_by=(0, 1))]
    return evaluators, lists


def lazy_gbfs(
    context: SearchContext,
    configuration: tuple[Sequence[Evaluator], list[OpenList]] | None = None,
    *,
    depth_weight: float = 0.0,
    stall_after: int = 0,
) -> list[int] | None:
    """A plan, or None once every reachable state that is not a dead end was expanded
    (the relaxation never declares a state with a plan a dead end).

    The open lists are popped in turn (:class:`AlternationOpenList`); a new best value of
    any evaluator boosts the preferred ones. Successors preferred by any evaluator are
    queued last, so that among equals they come out first.

    ``depth_weight`` w > 0 orders by value + g / w (weighted A*'s f = g + w·h, with g the
    depth at which a state was first reached): shorter paths first on a plateau.
    ``stall_after`` > 0 raises :class:`SearchStalled` after that many expansions in a row
    without a new best value of any evaluator.
    """
    task = context.task
    init = task.init
    if task.is_goal(init):
        return []
    evaluators, lists = configuration or lama_configuration(context)
    open_list = AlternationOpenList(lists)
    novelty = [NoveltyTable() for _ in evaluators]
    best = [INFINITY] * len(evaluators)
    values = [0.0] * len(evaluators)
    preferred: list[set[int] | frozenset[int]] = [_NO_ACTIONS] * len(evaluators)
    # the lists taking preferred successors, each with the evaluators whose preferred
    # actions it takes
    accepting = [sub.preferred_by for sub in lists]
    insertions = 0
    for sub in lists:
        if sub.preferred_by is None:
            insertions += 1
            sub.push((0, 0.0, insertions, init, -1))
    generated_before = context.generated
    parents: dict[State, tuple[State | None, int]] = {init: (None, -1)}
    depth: dict[State, int] = {init: 0}
    since_best = 0
    closed: set[State] = set()
    actions = task.actions
    while True:
        entry = open_list.pop()
        if entry is None:
            return None
        _, _, _, parent, action_index = entry
        # stop early enough that freeing the open lists still ends by the deadline
        context.tick((context.generated - generated_before) * RELEASE_SECONDS)
        if action_index < 0:
            state = parent
        else:
            state = actions[action_index].apply(parent)
            if state in parents:
                if state in closed or parents[state][0] is None:
                    continue
            else:
                parents[state] = (parent, action_index)
        if state in closed:
            continue
        closed.add(state)
        if task.is_goal(state):
            return path_to(parents, state)
        if not _evaluate(evaluators, state, parent, action_index, values):
            continue
        since_best += 1
        for position, value in enumerate(values):
            if value < best[position]:
                best[position] = value
                open_list.boost_preferred()
                since_best = 0
        if stall_after and since_best > stall_after:
            raise SearchStalled
        context.expanded += 1
        step = 0.0
        if depth_weight > 0:
            g = depth[state] = depth[parent] + 1 if action_index >= 0 else 0
            step = (g + 1) / depth_weight
        applicable = task.applicable(state)
        for position, evaluator in enumerate(evaluators):
            preferred[position] = evaluator.preferred(applicable)
        union = _union(preferred)
        taken = [None if by is None else _taken(preferred, by, union) for by in accepting]
        ordered = [i for i in applicable if i not in union]
        ordered.extend(i for i in applicable if i in union)
        for index in ordered:
            successor = actions[index].apply(state)
            context.generated += 1
            if successor in closed:
                continue
            entries: list[OpenEntry] = []
            for position, evaluator in enumerate(evaluators):
                value = values[position] + step
                novel = novelty[position].novel(
                    evaluator.partition(value, successor), successor.facts
                )
                insertions += 1
                entries.append((0 if novel else 1, value, -insertions, state, index))
            for sub, accepted in zip(lists, taken, strict=True):
                if accepted is None or index in accepted:
                    sub.push(entries[sub.evaluator])


def _evaluate(
    evaluators: Sequence[Evaluator], state: State, parent: State, action: int, values: list[float]
) -> bool:
    """Fill ``values`` in evaluator order; False at the first dead end."""
    for position, evaluator in enumerate(evaluators):
        value = evaluator.evaluate(state, parent, action)
        if value == INFINITY:
            return False
        values[position] = value
    return True


def _union(sets: list[set[int] | frozenset[int]]) -> set[int] | frozenset[int]:
    first = sets[0]
    if len(sets) == 1:
        return first
    merged = set(first)
    for other in sets[1:]:
        merged.update(other)
    return merged


def _taken(
    preferred: list[set[int] | frozenset[int]],
    by: tuple[int, ...],
    union: set[int] | frozenset[int],
) -> set[int] | frozenset[int]:
    """The actions some evaluator in ``by`` prefers."""
    if len(by) == len(preferred):
        return union
    return _union([preferred[position] for position in by])
