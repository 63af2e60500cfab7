"""Search: enforced hill climbing with helpful actions, then lazy greedy best-first search.

EHC (Hoffmann & Nebel's FF, as in Metric-FF) commits to the first state found
by breadth-first search over helpful actions whose relaxed-plan value is lower
than the current one. Two cheap shortcuts suit control-flow domains such as
the HRI domain, where most states have one or two applicable actions:

* a *forced* step (exactly one applicable action) is taken without evaluating
  the heuristic — every plan from that state starts with it;
* a *lookahead* (YAHSP style) applies the relaxed plan's actions in order while
  they are applicable and jumps there if that state is better.

FF's *added-goal deletion* orders the breadth-first search: a successor whose
relaxed plan deletes a goal fact the step just achieved (a crate stacked before
the one below it is in place) is only searched once the other states of the
plateau are exhausted, and a lookahead jump to such a state is refused.

Hill climbing may evaluate ``_CLIMB_BUDGET`` successors in all, its retry (below)
at most ``_RETRY_BUDGET`` of them: past that (wide plateaus, as in counters with
many counters, or depots when the helpful actions lead nowhere) best-first
search, which does not have to climb out of a plateau state by state, takes over.

If EHC gets stuck, the initial state is checked for a relaxed dead end
(UNSOLVABLE), EHC is retried without the lookahead and with all applicable
actions when the helpful ones lead nowhere, and finally a complete greedy
best-first search from the initial state decides: deferred evaluation (a
successor is evaluated only when popped, as in Fast Downward's lazy search),
duplicate detection, an open list of all successors alternating with a boosted
one of helpful-action successors, each ordered by novelty first, then value
(best-first width search's order: a successor is novel when it makes true a fact
that no successor with the same value and goal count made true before), and, when
the task has fact landmarks, two more ordered by LAMA's landmark count. Every
ordering is by integers (action indices, insertion counters, fact bit masks), so
the same task always gives the same plan, whatever ``PYTHONHASHSEED``.
"""

from __future__ import annotations

import enum
import heapq
import itertools
import time
from collections import deque
from dataclasses import dataclass, field

from hriplan.planner.heuristic import INFINITY, Evaluation, RelaxedPlanHeuristic
from hriplan.planner.landmarks import landmarks_for
from hriplan.planner.task import GroundTask, State

_TIME_CHECK_EVERY = 64
_BOOST = 1000
_RELEASE_SECONDS = 3e-7
"""Time to free one queued successor of lazy GBFS (its open-list entries): a search that
times out stops this much earlier per successor queued, so that unwinding its open lists
(millions of entries after a minute) still ends by the deadline."""
_CLIMB_BUDGET = 5000
"""Successors all improvement steps of hill climbing (both runs) may evaluate together."""
_RETRY_BUDGET = _CLIMB_BUDGET // 5
"""Of what is left of it, what the retry of hill climbing (all actions, no lookahead) may use."""
_PLATEAU_BUDGET = _CLIMB_BUDGET
"""States one breadth-first improvement step of hill climbing may expand (tests lower it)."""


_OpenEntry = tuple[int, float, int, State, int]
"""Lazy GBFS: (0 if novel else 1, parent value, -insertion, parent, action; -1: the state itself).

The successor is made again when its entry is popped: keeping every queued successor
would hold hundreds of thousands of states on a long search."""


class SearchOutcome(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"


@dataclass(slots=True)
class SearchResult:
    outcome: SearchOutcome
    plan: list[int] | None = None
    """Ground action indices."""
    expanded: int = 0
    evaluated: int = 0
    generated: int = 0
    phase: str = ""
    """Which algorithm found the plan (``ehc``, ``gbfs``: the lazy GBFS) or proved it unsolvable."""
    counts: dict[str, int] = field(default_factory=dict)


class _Timeout(Exception):
    pass


def heuristic_for(task: GroundTask) -> RelaxedPlanHeuristic:
    """The task's heuristic, built once and kept in ``task.cache`` (replanning reuses it)."""
    cached = task.cache.get("relaxed_plan_heuristic")
    if isinstance(cached, RelaxedPlanHeuristic):
        return cached
    made = RelaxedPlanHeuristic(task)
    task.cache["relaxed_plan_heuristic"] = made
    return made


class _Searcher:
    def __init__(
        self, task: GroundTask, deadline: float | None, heuristic: RelaxedPlanHeuristic | None
    ) -> None:
        self.task = task
        self.deadline = deadline
        self._heuristic = heuristic
        self.evaluations_before = heuristic.evaluations if heuristic is not None else 0
        self.expanded = 0
        self.generated = 0
        self.ticks = 0
        self.cache: dict[State, Evaluation] = {}
        self.plateau_budget = _PLATEAU_BUDGET
        self.climb_budget = _CLIMB_BUDGET
        self.goal_mask = task.goal[0].positive_mask if len(task.goal) == 1 else 0
        """Goal facts of a conjunctive goal (for added-goal deletion); 0 for a disjunction."""

    def heuristic(self) -> RelaxedPlanHeuristic:
        """Built on first use: a task solved by forced moves alone never needs it."""
        if self._heuristic is None:
            self._heuristic = heuristic_for(self.task)
            self.evaluations_before = self._heuristic.evaluations
        return self._heuristic

    def evaluations(self) -> int:
        if self._heuristic is None:
            return 0
        return self._heuristic.evaluations - self.evaluations_before

    def tick(self, reserve: float = 0.0) -> None:
        """Raise _Timeout (checked every few calls) once the deadline is less than
        ``reserve`` seconds away: the time the caller still needs to give up."""
        self.ticks += 1
        if (
            self.deadline is not None
            and self.ticks % _TIME_CHECK_EVERY == 0
            and time.monotonic() + reserve > self.deadline
        ):
            raise _Timeout

    def evaluate(self, state: State) -> Evaluation:
        cached = self.cache.get(state)
        if cached is None:
            if self.deadline is not None and time.monotonic() > self.deadline:
                raise _Timeout
            cached = self.heuristic().evaluate(state)
            self.cache[state] = cached
        return cached

    def result(self, outcome: SearchOutcome, plan: list[int] | None, phase: str) -> SearchResult:
        return SearchResult(
            outcome,
            plan,
            expanded=self.expanded,
            evaluated=self.evaluations(),
            generated=self.generated,
            phase=phase,
        )

    def successors(self, state: State) -> list[tuple[int, State]]:
        self.expanded += 1
        actions = self.task.actions
        result = [(i, actions[i].apply(state)) for i in self.task.applicable(state)]
        self.generated += len(result)
        return result

    # ------------------------------------------------------------------ EHC
    def ehc(self, *, lookahead: bool = True, helpful_only: bool = True) -> list[int] | None:
        """A plan, or None when hill climbing is stuck.

        ``helpful_only=False`` lets the breadth-first improvement step fall back
        to all applicable actions when the helpful ones lead nowhere better.
        """
        task = self.task
        state = task.init
        plan: list[int] = []
        # the states where a decision was taken: coming back to one would repeat the
        # same moves for ever (states, not their hashes: a collision of two hashes
        # must not stop hill climbing)
        on_path: set[State] = set()
        evaluation: Evaluation | None = None
        while not task.is_goal(state):
            self.tick()
            applicable = task.applicable(state)
            if not applicable:
                return None
            if len(applicable) == 1:
                # forced moves, applied in place (see GroundTask.follow_forced)
                steps, state, cycled = task.follow_forced(state, applicable[0], self.tick)
                self.expanded += len(steps)
                self.generated += len(steps)
                if cycled:
                    return None
                plan.extend(steps)
                evaluation = None
                continue
            if state in on_path:
                return None
            on_path.add(state)
            if evaluation is None:
                evaluation = self.evaluate(state)
            if evaluation.dead_end:
                return None
            jump = self.lookahead(state, evaluation, on_path) if lookahead else None
            if jump is None:
                jump = self.improve(state, evaluation, on_path, helpful_only=True)
            if jump is None and not helpful_only:
                jump = self.improve(state, evaluation, on_path, helpful_only=False)
            if jump is None:
                return None
            steps, state, evaluation = jump
            plan.extend(steps)
        return plan

    def lookahead(
        self, state: State, evaluation: Evaluation, on_path: set[State]
    ) -> tuple[list[int], State, Evaluation | None] | None:
        actions = self.task.actions
        remaining = [[a, reps] for a, reps in evaluation.relaxed_plan]
        steps: list[int] = []
        current = state
        seen = {state}
        progress = True
        while progress and remaining:
            progress = False
            for item in remaining:
                action_index, reps = item
                action = actions[action_index]
                while reps > 0 and action.applicable(current):
                    successor = action.apply(current)
                    if successor in seen or successor in on_path:
                        reps = 0
                        break
                    seen.add(successor)
                    steps.append(action_index)
                    current = successor
                    reps -= 1
                    progress = True
                item[1] = reps
            remaining = [item for item in remaining if item[1] > 0]
        if len(steps) < 2:
            return None
        if self.task.is_goal(current):
            return steps, current, None
        after = self.evaluate(current)
        if after.value < evaluation.value and not self.deletes_added_goal(state, current, after):
            return steps, current, after
        return None

    def deletes_added_goal(self, before: State, after: State, evaluation: Evaluation) -> bool:
        """FF's added-goal deletion: a goal fact made true on the way from ``before`` to
        ``after`` is deleted by the relaxed plan from ``after`` (achieved too early)."""
        added = after.facts & ~before.facts & self.goal_mask
        if not added:
            return False
        actions = self.task.actions
        return any(actions[a].effect.delete_mask & added for a, _ in evaluation.relaxed_plan)

    def improve(
        self, state: State, evaluation: Evaluation, on_path: set[State], *, helpful_only: bool
    ) -> tuple[list[int], State, Evaluation | None] | None:
        """Breadth-first search over helpful actions for a strictly better state."""
        task = self.task
        target = evaluation.value
        parents: dict[State, tuple[State | None, int]] = {state: (None, -1)}
        queue: deque[tuple[State, Evaluation]] = deque([(state, evaluation)])
        budget = self.plateau_budget
        # successors that delete a goal fact they just achieved come last: searched
        # only once the others are exhausted
        deferred: list[tuple[State, Evaluation]] = []
        while queue or deferred:
            if not queue:
                for item in deferred:
                    if item[1].value < target:
                        return _path(parents, item[0]), item[0], item[1]
                queue.extend(deferred)
                deferred = []
            current, current_eval = queue.popleft()
            self.tick()
            self.expanded += 1
            budget -= 1
            if budget < 0 or self.climb_budget < 0:
                # a plateau this wide (or this many) is better left to best-first search
                return None
            helpful = (current_eval.helpful if helpful_only else ()) or tuple(
                task.applicable(current)
            )
            for action_index in helpful:
                action = task.actions[action_index]
                if not action.applicable(current):
                    continue
                successor = action.apply(current)
                self.generated += 1
                if successor in parents or successor in on_path:
                    continue
                parents[successor] = (current, action_index)
                if task.is_goal(successor):
                    return _path(parents, successor), successor, None
                succ_eval = self.evaluate(successor)
                self.climb_budget -= 1
                if succ_eval.dead_end:
                    continue
                if self.deletes_added_goal(current, successor, succ_eval):
                    deferred.append((successor, succ_eval))
                    continue
                if succ_eval.value < target:
                    return _path(parents, successor), successor, succ_eval
                queue.append((successor, succ_eval))
        return None

    # ----------------------------------------------------------- lazy GBFS
    def lazy_gbfs(self) -> list[int] | None:
        """Complete GBFS with deferred evaluation, preferred operators, landmarks and novelty.

        Fast Downward's lazy greedy search: a successor is queued with its
        parent's value and only evaluated when popped, so a state with many
        applicable actions costs one evaluation instead of one per successor.
        Two open lists (all successors; successors through helpful actions)
        are popped in turn, the helpful one boosted after each new best value.

        When the task has fact landmarks (:mod:`hriplan.planner.landmarks`), two
        more open lists are ordered by the landmark count instead (LAMA, Richter &
        Westphal 2010: all successors; preferred ones, the helpful actions and those
        achieving a landmark that would be accepted or is required again), and the
        four are popped in turn; a new best value of either heuristic boosts the
        preferred lists. The count is path-dependent: each expanded state keeps the
        set of landmarks accepted on the path that first reached it. On blocks-world
        plateaus (depots) the count still goes down when a crate is cleared or lifted
        on the way to its place, where the relaxed plan's length does not (depots
        pfile6: unsolved after more than 90000 evaluations without, 13409 with).

        Each open list takes *novel* successors first, then by value (Lipovetzky &
        Geffner's best-first width search, BFWS(w, h)): a successor is novel when
        it makes true a fact that no successor queued before with the same value
        and the same number of unachieved goal facts had (for the landmark lists:
        the same landmark count). On a plateau this spreads
        the search over different arrangements instead of permuting one (lazy GBFS
        alone on depots: pfile9 13012 -> 7349 evaluations, pfile12 10411 -> 2872);
        numeric-only progress (counters) makes no fact novel after the first
        successors, so the order there is by value as before. Among equals, the newest
        entry comes first, helpful successors before the others (on wide plateaus,
        as in counters, this is 10x faster than first in, first out, for longer
        plans). None once every reachable state that is not a relaxed dead end was
        expanded (the relaxation never declares a state with a plan a dead end).
        """
        task = self.task
        init = task.init
        if task.is_goal(init):
            return []
        goal_mask = self.goal_mask
        landmarks = landmarks_for(task)
        generated_before = self.generated
        counter = itertools.count()
        parents: dict[State, tuple[State | None, int]] = {init: (None, -1)}
        # the open lists, preferred ones at odd positions: by relaxed-plan value (all
        # successors, helpful ones), then, with landmarks, by landmark count (all
        # successors, preferred ones)
        lists: list[list[_OpenEntry]] = [[(0, 0.0, next(counter), init, -1)], []]
        if landmarks is not None:
            lists.append([(0, 0.0, next(counter), init, -1)])
            lists.append([])
        n_lists = len(lists)
        closed: set[State] = set()
        # per (value, unachieved goal facts): the facts some queued successor made true
        seen_facts: dict[tuple[float, int], int] = {}
        # per landmark count: the same for the landmark lists
        seen_counted: dict[float, int] = {}
        accepted: dict[State, int] = {}
        if landmarks is not None:
            accepted[init] = landmarks.initial(init.facts)
        best = INFINITY
        best_count = INFINITY
        boost = 0
        turn = 0
        preferred_turn = 0
        actions = task.actions
        while True:
            chosen = -1
            if boost > 0:
                # boosted: the preferred lists in turn
                for step in range(n_lists // 2):
                    candidate = 2 * ((preferred_turn + step) % (n_lists // 2)) + 1
                    if lists[candidate]:
                        chosen = candidate
                        break
                preferred_turn += 1
            if chosen < 0:
                for step in range(n_lists):
                    candidate = (turn + step) % n_lists
                    if lists[candidate]:
                        chosen = candidate
                        break
                if chosen < 0:
                    break
            turn += 1
            if chosen % 2 == 1:
                boost = max(0, boost - 1)
            _, _, _, parent, action_index = heapq.heappop(lists[chosen])
            # stop early enough that freeing the open lists still ends by the deadline
            self.tick((self.generated - generated_before) * _RELEASE_SECONDS)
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
                return _path(parents, state)
            evaluation = self.evaluate(state)
            value = evaluation.value
            if value == INFINITY:
                continue
            if value < best:
                best = value
                boost += _BOOST
            count = 0.0
            wanted = 0
            if landmarks is not None:
                if action_index >= 0:
                    reached = landmarks.progress(accepted[parent], state.facts)
                    accepted[state] = reached
                else:
                    reached = accepted[state]
                count = float(landmarks.value(reached, state.facts))
                if count < best_count:
                    best_count = count
                    boost += _BOOST
                wanted = landmarks.wanted_facts(reached, state.facts)
            self.expanded += 1
            helpful_set = set(evaluation.helpful)
            applicable = task.applicable(state)
            preferred_set = helpful_set
            if wanted:
                preferred_set = set(helpful_set)
                for i in applicable:
                    if actions[i].effect.add_mask & wanted:
                        preferred_set.add(i)
            # preferred successors are queued last so that, among equals, they come out first
            ordered = [i for i in applicable if i not in preferred_set]
            ordered.extend(i for i in applicable if i in preferred_set)
            for index in ordered:
                successor = actions[index].apply(state)
                self.generated += 1
                if successor in closed:
                    continue
                key = (value, (goal_mask & ~successor.facts).bit_count())
                known = seen_facts.get(key, 0)
                novel = successor.facts & ~known
                if novel:
                    seen_facts[key] = known | successor.facts
                entry = (0 if novel else 1, value, -next(counter), state, index)
                heapq.heappush(lists[0], entry)
                if index in helpful_set:
                    heapq.heappush(lists[1], entry)
                if landmarks is not None:
                    known = seen_counted.get(count, 0)
                    novel = successor.facts & ~known
                    if novel:
                        seen_counted[count] = known | successor.facts
                    entry = (0 if novel else 1, count, -next(counter), state, index)
                    heapq.heappush(lists[2], entry)
                    if index in preferred_set:
                        heapq.heappush(lists[3], entry)
        return None


_ELIMINATION_BUDGET = 100_000
"""Action applications plan shortening may spend (a count, not a time: deterministic)."""


def eliminate_actions(
    task: GroundTask, plan: list[int], deadline: float | None = None
) -> list[int]:
    """``plan`` without redundant actions (Nakhost & Müller's action elimination).

    For each step, the plan is replayed without it, also dropping every later
    step that is no longer applicable; if the goal still holds, that shorter
    plan replaces it. The result is a valid plan whenever ``plan`` is one; the
    work stops after ``_ELIMINATION_BUDGET`` action applications, or at ``deadline``
    (the plan shortened so far is returned, so a timeout is never overrun).
    """
    actions = task.actions
    budget = _ELIMINATION_BUDGET
    states = [task.init]
    for action_index in plan:
        states.append(actions[action_index].apply(states[-1]))
    position = 0
    while position < len(plan) and budget > 0:
        if deadline is not None and time.monotonic() > deadline:
            break
        state = states[position]
        kept: list[int] = []
        for action_index in plan[position + 1 :]:
            action = actions[action_index]
            if action.applicable(state):
                state = action.apply(state)
                kept.append(action_index)
        budget -= len(plan) - position
        if task.is_goal(state):
            plan = plan[:position] + kept
            del states[position + 1 :]
            for action_index in kept:
                states.append(actions[action_index].apply(states[-1]))
        else:
            position += 1
    return plan


def _path(parents: dict[State, tuple[State | None, int]], state: State) -> list[int]:
    steps: list[int] = []
    current: State | None = state
    while current is not None:
        parent, action_index = parents[current]
        if parent is None:
            break
        steps.append(action_index)
        current = parent
    steps.reverse()
    return steps


def search(
    task: GroundTask,
    *,
    deadline: float | None = None,
    heuristic: RelaxedPlanHeuristic | None = None,
    use_ehc: bool = True,
) -> SearchResult:
    """Find a plan for ``task`` from ``task.init``.

    UNSOLVABLE is only returned when it is proved: the goal is unreachable in
    the relaxation of the initial state (checked as soon as hill climbing stops
    without a plan, or at the first choice point it meets), or GBFS exhausted
    the reachable space.
    """
    searcher = _Searcher(task, deadline, heuristic)
    # no closure over the searcher: compiled (mypyc), a closure and its environment form a
    # cycle that would keep every state searched alive until the next collection
    result = searcher.result
    try:
        if task.is_goal(task.init):
            return result(SearchOutcome.SOLVED, [], "init")
        if use_ehc:
            # hill climbing first: it evaluates the heuristic only where a choice is
            # to be made, so a task solved by forced moves alone never builds it
            plan = searcher.ehc(lookahead=True, helpful_only=True)
            if plan is not None:
                return result(SearchOutcome.SOLVED, plan, "ehc")
        if searcher.evaluate(task.init).dead_end:
            return result(SearchOutcome.UNSOLVABLE, None, "relaxation")
        if use_ehc:
            # the retry branches over every applicable action on a plateau: it gets a
            # smaller share of the budget before best-first search takes over
            searcher.climb_budget = min(searcher.climb_budget, _RETRY_BUDGET)
            plan = searcher.ehc(lookahead=False, helpful_only=False)
            if plan is not None:
                return result(SearchOutcome.SOLVED, plan, "ehc")
        plan = searcher.lazy_gbfs()
        if plan is not None:
            # best-first search on a plateau wanders: drop the detours
            return result(SearchOutcome.SOLVED, eliminate_actions(task, plan, deadline), "gbfs")
        return result(SearchOutcome.UNSOLVABLE, None, "gbfs")
    except _Timeout:
        return result(SearchOutcome.TIMEOUT, None, "")
