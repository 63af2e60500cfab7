"""A numeric relaxed-plan heuristic (FF's relaxed plan with numeric subgoaling).

Propositions of the relaxation: the facts, the negations of the facts that some
condition needs false, and the numeric conditions (``expr >= 0`` / ``expr > 0``;
an equality is split into two). A relaxed action achieves its add effects one
layer after it becomes applicable, the negations of its deletes likewise, and a
numeric condition after ``r`` repetitions when it raises the condition's
expression by ``δ`` per application (``r = ⌈gap / δ⌉``). ``δ`` is exact and
state-independent for constant increase/decrease effects on a linear condition;
for any other effect it is measured in the evaluated state, and an effect that
*might* raise the expression (but does not here) still counts with one
repetition. So a condition is only declared unreachable when no reachable action
can change it in the right direction: the heuristic never calls a state with a
plan a dead end.

The value is the number of action applications in the extracted relaxed plan
(repetitions included); helpful actions are the applicable actions that achieve
a subgoal of that plan.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

from hriplan.planner.task import (
    Const,
    GroundConjunction,
    GroundEffect,
    GroundTask,
    Linear,
    NumericCondition,
    NumExpr,
    State,
)

INFINITY = math.inf
_EPSILON = 1e-9


@dataclass(frozen=True, slots=True)
class _RelaxedCondition:
    """``expr >= 0`` (``strict``: ``> 0``)."""

    expr: NumExpr
    strict: bool
    variables: frozenset[int]


@dataclass(slots=True)
class _RelaxedAction:
    parent: int  # ground action index; -1 for a goal disjunct
    pre: tuple[int, ...]
    adds: tuple[int, ...]
    effect: GroundEffect | None
    static_contributions: tuple[tuple[int, float], ...]  # (condition index, delta)
    dynamic_contributions: tuple[int, ...]  # condition indices


@dataclass(frozen=True, slots=True)
class Evaluation:
    """h value, helpful actions (ascending ground action indices) and the relaxed plan."""

    value: float
    helpful: tuple[int, ...]
    relaxed_plan: tuple[tuple[int, int], ...]
    """(ground action, repetitions), in the order the relaxation reached them."""

    @property
    def dead_end(self) -> bool:
        return self.value == INFINITY


_DEAD_END = Evaluation(INFINITY, (), ())


class RelaxedPlanHeuristic:
    """Evaluates states of one :class:`GroundTask` (built once, evaluated many times)."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        n_facts = len(task.facts)
        self.n_facts = n_facts
        self.negative_props: dict[int, int] = {}
        self.conditions: list[_RelaxedCondition] = []
        self._condition_props: dict[NumericCondition, tuple[int, ...]] = {}
        self._next_prop = n_facts
        self._condition_base: list[int] = []  # prop id of each relaxed condition

        actions: list[_RelaxedAction] = []
        for index, action in enumerate(task.actions):
            pre = self._props(action.precondition)
            actions.append(self._relaxed(index, pre, action.effect))
            for conditional in action.conditional:
                for disjunct in conditional.condition:
                    actions.append(
                        self._relaxed(index, tuple(dict.fromkeys(pre + self._props(disjunct))), conditional)
                    )
        self.goal_prop = self._new_prop()
        for disjunct in task.goal:
            actions.append(_RelaxedAction(-1, self._props(disjunct), (self.goal_prop,), None, (), ()))
        self._finish_contributions(actions)
        self.actions = actions
        n_props = self._next_prop
        self.n_props = n_props
        pre_of: list[list[int]] = [[] for _ in range(n_props)]
        achievers: list[list[int]] = [[] for _ in range(n_props)]
        contributors: list[list[int]] = [[] for _ in self.conditions]
        for ra_index, ra in enumerate(actions):
            for p in ra.pre:
                pre_of[p].append(ra_index)
            for p in ra.adds:
                achievers[p].append(ra_index)
            for c, _ in ra.static_contributions:
                contributors[c].append(ra_index)
            for c in ra.dynamic_contributions:
                contributors[c].append(ra_index)
        self.pre_of = [tuple(x) for x in pre_of]
        self.achievers = [tuple(x) for x in achievers]
        self.contributors = [tuple(x) for x in contributors]
        self.pre_count = [len(ra.pre) for ra in actions]
        self.no_pre = tuple(i for i, ra in enumerate(actions) if not ra.pre)
        self.negative_list = tuple(self.negative_props.items())
        self.evaluations = 0

    # ---------------------------------------------------------------- building
    def _new_prop(self) -> int:
        prop = self._next_prop
        self._next_prop += 1
        return prop

    def _negative(self, fact: int) -> int:
        prop = self.negative_props.get(fact)
        if prop is None:
            prop = self._new_prop()
            self.negative_props[fact] = prop
        return prop

    def _condition(self, cond: NumericCondition) -> tuple[int, ...]:
        props = self._condition_props.get(cond)
        if props is not None:
            return props
        parts: list[tuple[NumExpr, bool]]
        if cond.op == "==":
            parts = [(cond.expr, False), (_negated(cond.expr), False)]
        else:
            parts = [(cond.expr, cond.op == ">")]
        made = []
        for expr, strict in parts:
            self.conditions.append(_RelaxedCondition(expr, strict, frozenset(expr.variables())))
            prop = self._new_prop()
            self._condition_base.append(prop)
            made.append(prop)
        props = tuple(made)
        self._condition_props[cond] = props
        return props

    def _props(self, conj: GroundConjunction) -> tuple[int, ...]:
        props: list[int] = list(conj.positive)
        props.extend(self._negative(f) for f in conj.negative)
        for cond in conj.numeric:
            props.extend(self._condition(cond))
        return tuple(props)

    def _relaxed(self, parent: int, pre: tuple[int, ...], effect: GroundEffect) -> _RelaxedAction:
        adds = list(effect.add)
        # negations needed by some condition are created lazily; deletes are
        # resolved after all conditions are known (see _finish_contributions)
        return _RelaxedAction(parent, pre, tuple(adds), effect, (), ())

    def _finish_contributions(self, actions: list[_RelaxedAction]) -> None:
        # Conditions with the same variable part (differing only in the constant)
        # form a family: an effect changes all of them by the same delta.
        family_of_key: dict[object, int] = {}
        families: list[list[int]] = []
        family_expr: list[_RelaxedCondition] = []
        for c_index, cond in enumerate(self.conditions):
            expr = cond.expr
            key: object = expr.terms if isinstance(expr, Linear) else ("tree", c_index)
            family = family_of_key.get(key)
            if family is None:
                family = len(families)
                family_of_key[key] = family
                families.append([])
                family_expr.append(cond)
            families[family].append(c_index)
        by_var: dict[int, list[int]] = {}
        for family, members in enumerate(families):
            for var in sorted(self.conditions[members[0]].variables):
                by_var.setdefault(var, []).append(family)
        for ra in actions:
            effect = ra.effect
            if effect is None:
                continue
            negs = tuple(self.negative_props[f] for f in effect.delete if f in self.negative_props)
            if negs:
                ra.adds = ra.adds + negs
            if not effect.numeric:
                continue
            touched: dict[int, None] = {}
            for var in sorted({a.var for a in effect.numeric}):
                for family in by_var.get(var, ()):
                    touched[family] = None
            static: list[tuple[int, float]] = []
            dynamic: list[int] = []
            for family in touched:
                delta = _constant_delta(family_expr[family], effect)
                if delta is None:
                    dynamic.extend(families[family])
                elif delta > 0:
                    static.extend((c_index, delta) for c_index in families[family])
            ra.static_contributions = tuple(static)
            ra.dynamic_contributions = tuple(dynamic)

    # -------------------------------------------------------------- evaluation
    def evaluate(self, state: State) -> Evaluation:
        """Relaxed plan for ``state`` (``value`` is infinite on a relaxed dead end)."""
        self.evaluations += 1
        facts, values = state
        n_props = self.n_props
        level = [INFINITY] * n_props
        supporter = [-1] * n_props
        repetitions: dict[int, int] = {}
        counter = self.pre_count[:]
        ra_level = [INFINITY] * len(self.actions)
        frontier: list[int] = []  # level-0 props
        bits = facts
        while bits:
            low = bits & -bits
            p = low.bit_length() - 1
            level[p] = 0
            frontier.append(p)
            bits ^= low
        for fact, prop in self.negative_list:
            if not facts >> fact & 1:
                level[prop] = 0
                frontier.append(prop)
        conditions = self.conditions
        base = self._condition_base
        gaps: list[float] = [0.0] * len(conditions)
        for c_index, cond in enumerate(conditions):
            value = cond.expr.evaluate(values)
            if value > 0 or (value == 0 and not cond.strict):
                prop = base[c_index]
                level[prop] = 0
                frontier.append(prop)
            else:
                gaps[c_index] = -value
        goal_prop = self.goal_prop
        if level[goal_prop] == 0:
            return Evaluation(0, (), ())

        actions = self.actions
        pre_of = self.pre_of
        heap: list[tuple[float, int]] = []
        current = 0.0

        def fire(ra_index: int, at: float) -> None:
            ra_level[ra_index] = at
            ra = actions[ra_index]
            nxt = at + 1
            for q in ra.adds:
                if level[q] > nxt:
                    level[q] = nxt
                    supporter[q] = ra_index
                    heapq.heappush(heap, (nxt, q))
            for c_index, delta in ra.static_contributions:
                q = base[c_index]
                if level[q] <= nxt:
                    continue
                reps = _repetitions(gaps[c_index], delta, conditions[c_index].strict)
                if level[q] > at + reps:
                    level[q] = at + reps
                    supporter[q] = ra_index
                    repetitions[q] = reps
                    heapq.heappush(heap, (at + reps, q))
            if ra.dynamic_contributions:
                effect = ra.effect
                assert effect is not None
                changed = list(values)
                for assignment in effect.numeric:
                    changed[assignment.var] = assignment.new_value(changed[assignment.var], values)
                for c_index in ra.dynamic_contributions:
                    q = base[c_index]
                    if level[q] <= nxt:
                        continue
                    cond = conditions[c_index]
                    delta = cond.expr.evaluate(changed) - cond.expr.evaluate(values)
                    reps = _repetitions(gaps[c_index], delta, cond.strict) if delta > 0 else 1
                    if level[q] > at + reps:
                        level[q] = at + reps
                        supporter[q] = ra_index
                        repetitions[q] = reps
                        heapq.heappush(heap, (at + reps, q))

        for ra_index in self.no_pre:
            fire(ra_index, 0)
        for p in frontier:
            for ra_index in pre_of[p]:
                counter[ra_index] -= 1
                if counter[ra_index] == 0:
                    fire(ra_index, 0)
        while level[goal_prop] == INFINITY:
            if not heap:
                return _DEAD_END
            current, p = heapq.heappop(heap)
            if current > level[p]:
                continue
            for ra_index in pre_of[p]:
                counter[ra_index] -= 1
                if counter[ra_index] == 0:
                    fire(ra_index, current)
        if level[goal_prop] == INFINITY:
            return _DEAD_END
        return self._extract(level, supporter, repetitions, ra_level, gaps, values)

    def _extract(
        self,
        level: list[float],
        supporter: list[int],
        repetitions: dict[int, int],
        ra_level: list[float],
        gaps: list[float],
        values: Sequence[float],
    ) -> Evaluation:
        actions = self.actions
        counts: dict[int, int] = {}
        order: dict[int, float] = {}
        marked = {self.goal_prop}
        stack = [self.goal_prop]
        subgoals: list[int] = []
        while stack:
            p = stack.pop()
            ra_index = supporter[p]
            if p != self.goal_prop:
                subgoals.append(p)
            ra = actions[ra_index]
            if ra.parent >= 0:
                reps = repetitions.get(p, 1)
                if counts.get(ra.parent, 0) < reps:
                    counts[ra.parent] = reps
                at = ra_level[ra_index]
                if order.get(ra.parent, INFINITY) > at:
                    order[ra.parent] = at
            for q in ra.pre:
                if level[q] > 0 and q not in marked:
                    marked.add(q)
                    stack.append(q)
        value = float(sum(counts.values()))
        helpful: set[int] = set()
        base = self._condition_base
        n_facts = self.n_facts
        for p in subgoals:
            if p < n_facts or p in self._negative_values():
                candidates = self.achievers[p]
            else:
                candidates = self.contributors[self._condition_index(p)]
            for ra_index in candidates:
                if ra_level[ra_index] == 0:
                    parent = actions[ra_index].parent
                    if parent >= 0:
                        helpful.add(parent)
        del base, gaps, values
        plan = tuple(
            (parent, counts[parent]) for parent in sorted(counts, key=lambda a: (order[a], a))
        )
        return Evaluation(value, tuple(sorted(helpful)), plan)

    def _negative_values(self) -> frozenset[int]:
        cached = getattr(self, "_negative_cache", None)
        if cached is None:
            cached = frozenset(self.negative_props.values())
            self._negative_cache = cached
        return cached

    def _condition_index(self, prop: int) -> int:
        cached = getattr(self, "_condition_index_cache", None)
        if cached is None:
            cached = {p: i for i, p in enumerate(self._condition_base)}
            self._condition_index_cache = cached
        return cached[prop]


def _negated(expr: NumExpr) -> NumExpr:
    if isinstance(expr, Linear):
        return Linear(tuple((v, -w) for v, w in expr.terms), -expr.constant)
    if isinstance(expr, Const):
        return Const(-expr.value)
    from hriplan.planner.task import Binary

    return Binary("-", Const(0.0), expr)


def _constant_delta(cond: _RelaxedCondition, effect: GroundEffect) -> float | None:
    """Exact change of a linear condition's expression per application, or None."""
    expr = cond.expr
    if not isinstance(expr, Linear):
        return None
    weights = dict(expr.terms)
    delta = 0.0
    for assignment in effect.numeric:
        weight = weights.get(assignment.var)
        if weight is None:
            continue
        rhs = assignment.expr
        if assignment.op not in ("increase", "decrease") or not isinstance(rhs, Const):
            return None
        step = rhs.value if assignment.op == "increase" else -rhs.value
        delta += weight * step
    return delta


def _repetitions(gap: float, delta: float, strict: bool) -> int:
    if not math.isfinite(gap) or not math.isfinite(delta) or delta <= 0:
        return 1
    ratio = gap / delta
    if strict:
        return max(1, math.floor(ratio + _EPSILON) + 1)
    return max(1, math.ceil(ratio - _EPSILON))
