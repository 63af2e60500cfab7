"""A numeric relaxed-plan heuristic (FF's relaxed plan with numeric subgoaling).

Propositions of the relaxation: the facts, the negations of the facts that some
condition needs false, and the numeric conditions ``expr >= 0`` / ``expr > 0``
(an equality is split into two). A relaxed action achieves its add effects one
layer after it becomes applicable, the negations of its deletes likewise, and a
numeric condition after ``r`` repetitions when it raises the condition's
expression by ``δ`` per application (``r = ⌈gap / δ⌉``).

``δ`` is exact and state-independent for constant increase/decrease effects on
a linear condition; an ``assign`` of a constant to the single variable of a
condition achieves it in one step when the assigned value satisfies it; for any
other effect ``δ`` is measured in the evaluated state, and an effect that
*might* raise the expression (but does not here) still counts with one
repetition. So a condition is only declared unreachable when no reachable action
can change it in the right direction: the heuristic never calls a state with a
plan a dead end.

Conditions that differ only in their constant (``current_component == 0``,
``== 1``, …) form a *family*: sorted by how hard they are, they are achieved in
that order, so the relaxation walks each family with a cursor instead of
touching every member at every contributing action (this keeps an evaluation
linear in the task size on control-flow domains).

The relaxed plan is extracted as in FF, from the goal's layer down: each
subgoal is achieved by its easiest achiever one layer below (smallest sum of
precondition levels), a numeric subgoal by the action and repetitions the
relaxation found. The value is the number of action applications in that plan
(repetitions included); helpful actions are the applicable actions that achieve
a subgoal of that plan.
"""

from __future__ import annotations

import bisect
import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from hriplan.planner.task import (
    Binary,
    Const,
    GroundConjunction,
    GroundEffect,
    GroundTask,
    Linear,
    NumericCondition,
    NumExpr,
    State,
    linearize,
)

INFINITY = math.inf
_UNREACHED = 1 << 40
_BYTE_BITS: tuple[tuple[int, ...], ...] = tuple(
    tuple(bit for bit in range(8) if byte >> bit & 1) for byte in range(256)
)
"""The level of a proposition or relaxed action not reached (levels are whole numbers)."""
_EPSILON = 1e-9
REPAIR_ROUNDS = 4
"""Rounds of :meth:`RelaxedPlanHeuristic._shortfall` repeating the relaxed plan's own
actions to pay for what it consumes (a chain load-produce-harvest is three deep)."""


@dataclass(slots=True)
class _Family:
    """Conditions ``expr + constant >= 0`` (or ``> 0``) sharing ``expr``, easiest first."""

    expr: NumExpr
    linear: bool
    variables: frozenset[int]
    single_var: int  # the variable when expr is weight·x, else -1
    weight: float
    members: list[int] = field(default_factory=list)  # props, sorted
    constants: list[float] = field(default_factory=list)
    stricts: list[bool] = field(default_factory=list)
    thresholds: list[float] = field(default_factory=list)  # -constant, ascending


@dataclass(slots=True)
class _RelaxedAction:
    parent: int  # ground action index; -1 for a goal disjunct
    pre: tuple[int, ...]
    adds: tuple[int, ...]
    effect: GroundEffect | None
    increments: tuple[tuple[int, float], ...] = ()  # (family, delta > 0)
    assignments: tuple[tuple[int, float], ...] = ()  # (family, value of expr afterwards)
    dynamic: tuple[int, ...] = ()  # families handled member by member
    deferred: tuple[int, ...] = ()  # dynamic families left to a rated variant when the
    # effect does not raise them in the evaluated state
    rated: tuple[tuple[int, int, int], ...] = ()  # a rated variant's (family, rate family,
    # rate member): it raises the family at the rate's value once the rate is positive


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
_AT_GOAL = Evaluation(0.0, (), ())


def _split(cond: NumericCondition) -> list[tuple[NumExpr, bool]]:
    """``expr op 0`` as one or two ``expr' >= 0`` / ``> 0`` (an equality gives two)."""
    if cond.op == "==":
        return [(cond.expr, False), (_negated(cond.expr), False)]
    return [(cond.expr, cond.op == ">")]


def _negated(expr: NumExpr) -> NumExpr:
    if isinstance(expr, Linear):
        return Linear(tuple((v, -w) for v, w in expr.terms), -expr.constant)
    if isinstance(expr, Const):
        return Const(-expr.value)
    return Binary("-", Const(0.0), expr)


class RelaxedPlanHeuristic:
    """Evaluates states of one :class:`GroundTask` (built once, evaluated many times)."""

    def __init__(self, task: GroundTask, *, resources: bool = False) -> None:
        self.task = task
        n_facts = len(task.facts)
        self.n_facts = n_facts
        self._next_prop = n_facts
        self.negative_props: dict[int, int] = {}
        self._condition_props: dict[NumericCondition, tuple[int, ...]] = {}
        self._family_of_key: dict[object, int] = {}
        self.families: list[_Family] = []
        self._pending_members: list[list[tuple[float, bool, int]]] = []
        self.prop_family: dict[int, tuple[int, int]] = {}

        actions: list[_RelaxedAction] = []
        for index, action in enumerate(task.actions):
            pre = self._props(action.precondition)
            actions.append(_RelaxedAction(index, pre, action.effect.add, action.effect))
            for conditional in action.conditional:
                for disjunct in conditional.condition:
                    both = tuple(dict.fromkeys(pre + self._props(disjunct)))
                    actions.append(_RelaxedAction(index, both, conditional.add, conditional))
        self.goal_prop = self._new_prop()
        for disjunct in task.goal:
            actions.append(_RelaxedAction(-1, self._props(disjunct), (self.goal_prop,), None))
        rates = self._rate_conditions(actions)
        self._sort_families()
        self._contributions(actions)
        # numeric goals, to check the relaxed plan's net numeric effect on them
        self.goal_members: tuple[tuple[int, int], ...] = ()
        if len(task.goal) == 1:
            self.goal_members = tuple(
                self.prop_family[p] for p in actions[-1].pre if p in self.prop_family
            )
        self._rated_variants(actions, rates)
        self.resources = resources
        """Also check the relaxed plan's consumption of what its actions require (see
        :meth:`_shortfall`), not only its effect on numeric goals. Best-first search turns
        it on when some consumed quantity is never replenished (:attr:`unreplenished`)."""
        self._deltas: dict[int, tuple[tuple[int, float], ...]] = {}
        self.actions = actions
        increasers: list[list[tuple[int, float]]] = [[] for _ in self.families]
        for ra_index, ra in enumerate(actions):
            if ra.parent >= 0:
                for index, delta in ra.increments:
                    increasers[index].append((ra_index, delta))
        self.increasers = [tuple(x) for x in increasers]
        """Per family, the relaxed actions raising it by a constant, and by how much."""
        self.n_props = self._next_prop
        pre_of: list[list[int]] = [[] for _ in range(self.n_props)]
        for ra_index, ra in enumerate(actions):
            for p in ra.pre:
                pre_of[p].append(ra_index)
        self.pre_of = [tuple(x) for x in pre_of]
        self.pre_count = [len(ra.pre) for ra in actions]
        self.ra_adds = [ra.adds for ra in actions]
        achievers: list[list[int]] = [[] for _ in range(self.n_props)]
        for ra_index, adds in enumerate(self.ra_adds):
            for p in adds:
                achievers[p].append(ra_index)
        self.achievers = [tuple(x) for x in achievers]
        self.ra_numeric = [
            bool(ra.increments or ra.assignments or ra.dynamic or ra.rated) for ra in actions
        ]
        self.no_pre = tuple(i for i, ra in enumerate(actions) if not ra.pre)
        family_of_prop = [-1] * self.n_props
        for prop, (family_index, _) in self.prop_family.items():
            family_of_prop[prop] = family_index
        self.family_of_prop = family_of_prop
        pre_families: list[set[int]] = [set() for _ in task.actions]
        for ra in actions:
            if ra.parent >= 0:
                for p in ra.pre:
                    if family_of_prop[p] >= 0:
                        pre_families[ra.parent].add(family_of_prop[p])
        self.pre_families = [frozenset(x) for x in pre_families]
        """Per ground action, the families its precondition (or a conditional effect's
        condition) tests."""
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
        made = []
        for expr, strict in _split(cond):
            if isinstance(expr, Linear):
                key: object = expr.terms
                constant = expr.constant
                base: NumExpr = Linear(expr.terms, 0.0)
            else:
                key = ("tree", len(self.families))
                constant = 0.0
                base = expr
            family = self._family_of_key.get(key)
            if family is None:
                family = len(self.families)
                self._family_of_key[key] = family
                single = isinstance(base, Linear) and len(base.terms) == 1
                self.families.append(
                    _Family(
                        base,
                        isinstance(base, Linear),
                        frozenset(base.variables()),
                        base.terms[0][0] if single and isinstance(base, Linear) else -1,
                        base.terms[0][1] if single and isinstance(base, Linear) else 0.0,
                    )
                )
                self._pending_members.append([])
            prop = self._new_prop()
            self._pending_members[family].append((constant, strict, prop))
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

    def _sort_families(self) -> None:
        for index, family in enumerate(self.families):
            # easiest first: largest constant, then non-strict before strict
            pending = sorted(self._pending_members[index], key=lambda m: (-m[0], m[1], m[2]))
            for position, (constant, strict, prop) in enumerate(pending):
                family.members.append(prop)
                family.constants.append(constant)
                family.stricts.append(strict)
                family.thresholds.append(-constant)
                self.prop_family[prop] = (index, position)
        self._pending_members = []  # sorted into the families: free it

    def _rate_conditions(self, actions: list[_RelaxedAction]) -> list[tuple[int, int, int]]:
        """For each linear effect ``increase x e`` (``e`` not constant: a rate such as
        fo-counters' ``rate_value``) and family it changes, the condition ``Δ > 0`` on its
        change Δ = Σ ±weight·e: (relaxed action, family, proposition of ``Δ > 0``).

        Measured in the evaluated state, such an effect raises nothing while its rate is 0;
        counted then with one repetition (as before), the relaxation saw every counter as
        one step from any value. With the condition, a rated variant of the action raises
        the family only once the rate is positive, so the relaxed plan raises the rate first
        (ENHSP's subgoaling over linear effects, approximated by the rate's first value)."""
        by_var: dict[int, list[int]] = {}
        for index, family in enumerate(self.families):
            if family.linear:
                for var in sorted(family.variables):
                    by_var.setdefault(var, []).append(index)
        found: list[tuple[int, int, int]] = []
        for ra_index, ra in enumerate(actions):
            effect = ra.effect
            if effect is None or not effect.numeric:
                continue
            touched: dict[int, None] = {}
            for assignment in effect.numeric:
                for family_index in by_var.get(assignment.var, ()):
                    touched[family_index] = None
            for family_index in touched:
                change = _linear_change(self.families[family_index], effect)
                if change is None or not change.terms:
                    continue
                (prop,) = self._condition(NumericCondition(change, ">"))
                found.append((ra_index, family_index, prop))
        return found

    def _rated_variants(
        self, actions: list[_RelaxedAction], rates: list[tuple[int, int, int]]
    ) -> None:
        """Append one rated variant per (relaxed action, family, rate condition)."""
        deferred: dict[int, list[int]] = {}
        for ra_index, family_index, prop in rates:
            ra = actions[ra_index]
            if family_index not in ra.dynamic:
                continue
            rate_family, rate_position = self.prop_family[prop]
            deferred.setdefault(ra_index, []).append(family_index)
            pre = tuple(dict.fromkeys((*ra.pre, prop)))
            actions.append(
                _RelaxedAction(
                    ra.parent,
                    pre,
                    (),
                    ra.effect,
                    rated=((family_index, rate_family, rate_position),),
                )
            )
        for ra_index, families in deferred.items():
            actions[ra_index].deferred = tuple(families)

    def _constant_deltas(self, action_index: int) -> tuple[tuple[int, float], ...]:
        found = self._deltas.get(action_index)
        if found is None:
            found = tuple(
                (a.var, a.expr.value if a.op == "increase" else -a.expr.value)
                for a in self.task.actions[action_index].effect.numeric
                if a.op in ("increase", "decrease") and isinstance(a.expr, Const)
            )
            self._deltas[action_index] = found
        return found

    def _summed_deltas(self, counts: dict[int, int]) -> dict[int, float]:
        """Each variable's total constant change over the relaxed plan's repeated actions."""
        deltas: dict[int, float] = {}
        for parent, reps in counts.items():
            for var, delta in self._constant_deltas(parent):
                deltas[var] = deltas.get(var, 0.0) + delta * reps
        return deltas

    def _goal_interference(self, counts: dict[int, int], values: Sequence[float]) -> float:
        """Repetitions still missing for numeric goals once the relaxed plan's constant
        increments and decrements are all applied (the relaxation ignores that raising
        one counter can break a goal that held, as in chains ``x1 < x2 < x3``)."""
        deltas = self._summed_deltas(counts)
        if not deltas:
            return 0.0
        changed = list(values)
        for var, delta in deltas.items():
            changed[var] += delta
        penalty = 0.0
        for index, position in self.goal_members:
            family = self.families[index]
            if family.variables.isdisjoint(deltas):
                continue
            total = family.expr.evaluate(changed) + family.constants[position]
            strict = family.stricts[position]
            if total > 0 or (total == 0 and not strict):
                continue
            best = self.best_delta[index]
            if best > 0:
                penalty += _repetitions(-total, best, strict)
        return penalty

    def _shortfall(
        self,
        exploration: _Exploration,
        counts: dict[int, int],
        order: dict[int, int],
        queued: set[int],
        subgoals: set[int],
        relied: set[int],
    ) -> float:
        """Repetitions still missing once the relaxed plan's constant increments and
        decrements are all applied, for its numeric goals (as :meth:`_goal_interference`)
        and for the numeric preconditions it relies on, which must still hold before their
        last consumer: the relaxation ignores decreases, so a plan that unloads three units
        from a truck it loaded once, or flies further than its fuel, looked one step away.

        A shortfall is paid by repeating the plan's own action that raises the quantity
        most (the truck's load) or else the relaxation's cheapest increase, whose
        preconditions are then supported as subgoals (drive to the mill); what those
        consume is checked in the next round (loading empties the mill's storage: produce
        more), for up to :data:`REPAIR_ROUNDS` rounds. With nothing to replenish it, the
        consumers the plan cannot pay for count instead. ``counts`` gets the repairs."""
        values = exploration.values
        level = exploration.level
        prop_family = self.prop_family
        before = sum(counts.values())
        penalty = 0.0
        repaired: set[int] = set()  # variables found short: what refills them must not
        # take from another one (unloading at the mill to refill the mill's storage)
        for _ in range(REPAIR_ROUNDS):
            deltas = self._summed_deltas(counts)
            if not deltas:
                break
            changed = list(values)
            for var, delta in deltas.items():
                changed[var] += delta
            # (family, precondition?) -> hardest member
            checks: dict[tuple[int, bool], int] = {}
            for index, position in self.goal_members:
                if checks.get((index, False), -1) < position:
                    checks[index, False] = position
            for p in subgoals | relied:
                found = prop_family.get(p)
                if found is not None and checks.get((found[0], True), -1) < found[1]:
                    checks[found[0], True] = found[1]
            penalty = 0.0
            more: dict[int, tuple[int, int]] = {}  # action -> (repetitions, relaxed action)
            for (index, precondition), position in checks.items():
                family = self.families[index]
                if not family.linear or family.variables.isdisjoint(deltas):
                    continue
                total = family.expr.evaluate(changed) + family.constants[position]
                largest = self._largest_decrease(family, counts, index) if precondition else 0.0
                total += largest
                strict = family.stricts[position]
                if total > 0 or (total == 0 and not strict):
                    continue
                repaired.update(family.variables)
                ra_index, delta = self._cheapest_increase(
                    exploration, index, -total, strict, repaired
                )
                maker = self.actions[ra_index].parent if ra_index >= 0 else -1
                if maker >= 0:
                    reps = _repetitions(-total, delta, strict)
                    if more.get(maker, (0, -1))[0] < reps:
                        more[maker] = (reps, ra_index)
                    continue
                best = self.best_delta[index]
                if best > 0:
                    penalty += _repetitions(-total, best, strict)
                elif largest > 0:
                    # nothing replenishes it (a satellite's fuel): the consumers this plan
                    # cannot pay for, each to be replaced by a cheaper way
                    penalty += _repetitions(-total, largest, strict)
                elif precondition:
                    penalty += 1  # another action spends what this one needs: one detour
            if not more:
                break
            layers: dict[int, list[int]] = {}
            for maker, (reps, ra_index) in more.items():
                counts[maker] = counts.get(maker, 0) + reps
                if ra_index < 0:
                    continue
                at = exploration.ra_level[ra_index]
                if order.get(maker, _UNREACHED) > at:
                    order[maker] = at
                for q in self.actions[ra_index].pre:
                    if level[q] > 0 and q not in queued:
                        queued.add(q)
                        layers.setdefault(level[q], []).append(q)
                    elif q in prop_family:
                        relied.add(q)
            if layers:
                self._support(exploration, layers, queued, subgoals, relied, counts, order)
        return sum(counts.values()) - before + penalty

    def _takes_from(self, parent: int, variables: set[int]) -> bool:
        """Whether ground action ``parent`` decreases one of ``variables`` by a constant."""
        return any(delta < 0 and var in variables for var, delta in self._constant_deltas(parent))

    def _largest_increase(
        self, family: _Family, counts: dict[int, int], repaired: set[int]
    ) -> tuple[int, float]:
        """The relaxed plan's action raising ``family`` most by one application (and by
        how much) without taking from a ``repaired`` variable; -1 when there is none."""
        expr = family.expr
        assert isinstance(expr, Linear)
        weights = dict(expr.terms)
        found = -1
        largest = 0.0
        for parent in sorted(counts):
            change = 0.0
            for var, delta in self._constant_deltas(parent):
                weight = weights.get(var)
                if weight is not None:
                    change += weight * delta
            if change > largest + _EPSILON and not self._takes_from(parent, repaired):
                largest = change
                found = parent
        return found, largest

    def _cheapest_increase(
        self,
        exploration: _Exploration,
        index: int,
        gap: float,
        strict: bool,
        repaired: set[int],
    ) -> tuple[int, float]:
        """The relaxed action reached in ``exploration`` that closes ``gap`` of family
        ``index`` soonest (its level plus repetitions) without taking from a ``repaired``
        variable, and its increase; (-1, 0) if there is none."""
        ra_level = exploration.ra_level
        best_at = _UNREACHED
        found = (-1, 0.0)
        for ra_index, delta in self.increasers[index]:
            at = ra_level[ra_index]
            if at >= best_at:
                continue
            finish = at + _repetitions(gap, delta, strict)
            if finish < best_at and not self._takes_from(self.actions[ra_index].parent, repaired):
                best_at = finish
                found = (ra_index, delta)
        return found

    def _largest_decrease(self, family: _Family, counts: dict[int, int], index: int) -> float:
        """The largest decrease of ``family`` (number ``index``) by one application of a
        relaxed plan action that needs it in its precondition: that action's own
        consumption may come after the check (an unload needs cargo and takes it), another
        action's may not (changing a mill's product takes the changes its production
        needs left)."""
        expr = family.expr
        assert isinstance(expr, Linear)
        weights = dict(expr.terms)
        pre_families = self.pre_families
        largest = 0.0
        for parent in counts:
            if index not in pre_families[parent]:
                continue
            change = 0.0
            for var, delta in self._constant_deltas(parent):
                weight = weights.get(var)
                if weight is not None:
                    change += weight * delta
            if -change > largest:
                largest = -change
        return largest

    def _contributions(self, actions: list[_RelaxedAction]) -> None:
        self.best_delta = [0.0] * len(self.families)
        consumed: set[int] = set()  # families some action decreases by a constant
        raised: set[int] = set()  # families raised by an assignment or a measured effect
        by_var: dict[int, list[int]] = {}
        for index, family in enumerate(self.families):
            for var in sorted(family.variables):
                by_var.setdefault(var, []).append(index)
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
                for family_index in by_var.get(var, ()):
                    touched[family_index] = None
            increments: list[tuple[int, float]] = []
            assignments: list[tuple[int, float]] = []
            dynamic: list[int] = []
            for index in touched:
                family = self.families[index]
                delta = _constant_delta(family, effect)
                if delta is not None:
                    if delta > 0:
                        increments.append((index, delta))
                    continue
                value = _constant_assignment(family, effect)
                if value is not None:
                    assignments.append((index, value))
                else:
                    dynamic.append(index)
            ra.increments = tuple(increments)
            for index, delta in increments:
                if delta > self.best_delta[index]:
                    self.best_delta[index] = delta
            ra.assignments = tuple(assignments)
            ra.dynamic = tuple(dynamic)
            raised.update(assignments_or_dynamic(assignments, dynamic))
            for index in touched:
                delta = _constant_delta(self.families[index], effect)
                if delta is not None and delta < 0:
                    consumed.add(index)
        self.unreplenished = frozenset(
            index
            for index in consumed
            if self.best_delta[index] <= 0 and index not in raised and self.families[index].linear
        )
        """Families some action decreases by a constant and nothing raises (a fuel without
        refuelling): while they are ample the relaxation cannot tell a wasteful state from
        a frugal one; :meth:`_shortfall` can."""

    # -------------------------------------------------------------- evaluation
    def evaluate(self, state: State) -> Evaluation:
        """Relaxed plan for ``state`` (``value`` is infinite on a relaxed dead end)."""
        self.evaluations += 1
        exploration = _Exploration(self, state)
        if exploration.done[self.goal_prop]:
            return _AT_GOAL
        if not exploration.explore():
            return _DEAD_END
        return self._extract(exploration)

    def _support(
        self,
        exploration: _Exploration,
        layers: dict[int, list[int]],
        queued: set[int],
        subgoals: set[int],
        relied: set[int],
        counts: dict[int, int],
        order: dict[int, int],
    ) -> None:
        """FF's extraction of the subgoals in ``layers``, from the top layer down: each
        subgoal is achieved by its easiest achiever one layer below (the smallest sum of
        precondition levels; the lowest index on ties), whose preconditions become
        subgoals; ``counts`` gets each action's repetitions."""
        level = exploration.level
        supporter = exploration.supporter
        repetitions = exploration.repetitions
        ra_level = exploration.ra_level
        actions = self.actions
        achievers = self.achievers
        prop_family = self.prop_family
        goal_prop = self.goal_prop
        resources = self.resources
        while layers:
            layer = max(layers)
            if layer <= 0:
                break
            for p in layers.pop(layer):
                if p != goal_prop:
                    subgoals.add(p)
                ra_index = supporter[p]
                if p not in repetitions and p not in prop_family:
                    below = level[p] - 1
                    best = _UNREACHED
                    for candidate in achievers[p]:
                        if ra_level[candidate] == below:
                            difficulty = 0
                            for q in actions[candidate].pre:
                                difficulty += level[q]
                            if difficulty < best:
                                best = difficulty
                                ra_index = candidate
                ra = actions[ra_index]
                if ra.parent >= 0:
                    reps = repetitions.get(p, 1)
                    if counts.get(ra.parent, 0) < reps:
                        counts[ra.parent] = reps
                    at = ra_level[ra_index]
                    if order.get(ra.parent, _UNREACHED) > at:
                        order[ra.parent] = at
                for q in ra.pre:
                    if level[q] > 0 and q not in queued:
                        queued.add(q)
                        layers.setdefault(level[q], []).append(q)
                    elif resources and q in prop_family:
                        relied.add(q)  # a numeric precondition that holds: consumed?

    def _extract(self, exploration: _Exploration) -> Evaluation:
        level = exploration.level
        values = exploration.values
        actions = self.actions
        counts: dict[int, int] = {}
        order: dict[int, int] = {}
        goal_prop = self.goal_prop
        layers: dict[int, list[int]] = {level[goal_prop]: [goal_prop]}
        queued = {goal_prop}
        subgoals: set[int] = set()
        relied: set[int] = set()
        self._support(exploration, layers, queued, subgoals, relied, counts, order)
        value = float(sum(counts.values()))
        if self.resources:
            value += self._shortfall(exploration, counts, order, queued, subgoals, relied)
        elif self.goal_members:
            value += self._goal_interference(counts, values)
        subgoal_positions: dict[int, int] = {}  # family -> easiest subgoal position
        for p in subgoals:
            fp = self.prop_family.get(p)
            if fp is not None and subgoal_positions.get(fp[0], 1 << 60) > fp[1]:
                subgoal_positions[fp[0]] = fp[1]
        helpful: set[int] = set()
        for ra_index in exploration.level0_actions:
            ra = actions[ra_index]
            if ra.parent < 0 or ra.parent in helpful:
                continue
            if any(q in subgoals for q in ra.adds):
                helpful.add(ra.parent)
                continue
            if (
                any(index in subgoal_positions for index, _ in ra.increments)
                or any(
                    index in subgoal_positions and index not in ra.deferred
                    for index in ra.dynamic
                )
                or any(index in subgoal_positions for index, _, _ in ra.rated)
            ):
                helpful.add(ra.parent)
                continue
            for index, value_after in ra.assignments:
                position = subgoal_positions.get(index)
                if (
                    position is not None
                    and _satisfied_prefix(self.families[index], value_after) > position
                ):
                    helpful.add(ra.parent)
                    break
        plan = tuple(
            (parent, counts[parent]) for parent in sorted(counts, key=lambda a: (order[a], a))
        )
        return Evaluation(value, tuple(sorted(helpful)), plan)


class _Exploration:
    """One evaluation's relaxed exploration: the per-state tables and the level queue.

    A class rather than closures inside ``evaluate``: compiled with mypyc, nested
    functions share one environment object that refers to them, a reference cycle that
    would leave every evaluation's tables to the (paused) cyclic collector."""

    __slots__ = (
        "actions",
        "assign_front",
        "buckets",
        "counter",
        "cursor",
        "done",
        "families",
        "family_value",
        "goal_prop",
        "heuristic",
        "increment_front",
        "level",
        "level0_actions",
        "levels_ahead",
        "n_props",
        "ra_adds",
        "ra_level",
        "ra_numeric",
        "repetitions",
        "scheduled",
        "supporter",
        "values",
    )

    def __init__(self, heuristic: RelaxedPlanHeuristic, state: State) -> None:
        facts, values = state.facts, state.values
        self.heuristic = heuristic
        self.values = values
        n_props = heuristic.n_props
        self.n_props = n_props
        level = [_UNREACHED] * n_props
        done = [False] * n_props
        self.level = level
        self.done = done
        self.supporter = [-1] * n_props  # numeric propositions only: the others get
        # their easiest achiever when the relaxed plan is extracted
        self.repetitions: dict[int, int] = {}
        self.counter = heuristic.pre_count[:]
        self.actions = heuristic.actions
        self.ra_level = [_UNREACHED] * len(heuristic.actions)
        self.ra_adds = heuristic.ra_adds
        self.ra_numeric = heuristic.ra_numeric
        self.goal_prop = heuristic.goal_prop
        self.level0_actions: list[int] = []
        frontier: list[int] = []
        base = 0
        for byte in facts.to_bytes((facts.bit_length() + 7) // 8, "little"):
            if byte:
                for offset in _BYTE_BITS[byte]:
                    frontier.append(base + offset)
            base += 8
        for fact, prop in heuristic.negative_list:
            if not facts >> fact & 1:
                frontier.append(prop)
        families = heuristic.families
        self.families = families
        n_families = len(families)
        family_value = [0.0] * n_families
        cursor = [0] * n_families
        for index, family in enumerate(families):
            value = family.expr.evaluate(values)
            family_value[index] = value
            position = 0
            constants = family.constants
            stricts = family.stricts
            members = family.members
            size = len(members)
            while position < size:
                total = value + constants[position]
                if total > 0 or (total == 0 and not stricts[position]):
                    frontier.append(members[position])
                    position += 1
                else:
                    break
            cursor[index] = position
        self.family_value = family_value
        self.cursor = cursor
        for p in frontier:
            level[p] = 0
            done[p] = True
        # a bucket queue: levels are whole numbers, so one list per level replaces a heap
        # of (level, prop) pairs; a heap of the levels themselves (numeric repetitions make
        # them sparse) says which comes next; within a level, entries are taken in
        # ascending order, as from the heap of pairs
        self.buckets: dict[int, list[int]] = {1: []}
        self.levels_ahead: list[int] = [1]
        self.increment_front: list[list[tuple[int, float, int]]] = [
            [] for _ in range(n_families)
        ]
        self.assign_front: list[list[tuple[int, int, int]]] = [[] for _ in range(n_families)]
        self.scheduled = [_UNREACHED] * n_families
        if done[self.goal_prop]:
            return
        pre_of = heuristic.pre_of
        counter = self.counter
        for ra_index in heuristic.no_pre:
            self.fire(ra_index, 0)
        for p in frontier:
            for ra_index in pre_of[p]:
                remaining = counter[ra_index] - 1
                counter[ra_index] = remaining
                if not remaining:
                    self.fire(ra_index, 0)

    def best_for(self, index: int, position: int) -> tuple[int, int, int]:
        """(level, relaxed action, repetitions) achieving member ``position`` of a family."""
        family = self.families[index]
        gap = -(self.family_value[index] + family.constants[position])
        strict = family.stricts[position]
        best = (_UNREACHED, -1, 0)
        for at, delta, ra_index in self.increment_front[index]:
            reps = _repetitions(gap, delta, strict)
            if at + reps < best[0]:
                best = (at + reps, ra_index, reps)
        for at, bound, ra_index in self.assign_front[index]:
            if bound > position and at + 1 < best[0]:
                best = (at + 1, ra_index, 1)
        return best

    def schedule(self, index: int) -> None:
        """Queue the family's easiest unreached member at the level it can be reached."""
        members = self.families[index].members
        done = self.done
        position = self.cursor[index]
        while position < len(members) and done[members[position]]:
            position += 1
        self.cursor[index] = position
        if position >= len(members):
            return
        at = self.best_for(index, position)[0]
        if at < self.scheduled[index]:
            self.scheduled[index] = at
            self.push(at, self.n_props + index)

    def push(self, at: int, item: int) -> None:
        found = self.buckets.get(at)
        if found is None:
            self.buckets[at] = [item]
            heapq.heappush(self.levels_ahead, at)
        else:
            found.append(item)

    def fire(self, ra_index: int, at: int) -> None:
        """The relaxed action becomes applicable at level ``at``."""
        self.ra_level[ra_index] = at
        if at == 0:
            self.level0_actions.append(ra_index)
        nxt = at + 1
        level = self.level
        for q in self.ra_adds[ra_index]:
            if level[q] > nxt:
                level[q] = nxt
                self.push(nxt, q)
        if self.ra_numeric[ra_index]:
            self.fire_numeric(ra_index, at, nxt)

    def fire_numeric(self, ra_index: int, at: int, nxt: int) -> None:
        ra = self.actions[ra_index]
        for index, delta in ra.increments:
            front = self.increment_front[index]
            if not front or delta > front[-1][1]:
                front.append((at, delta, ra_index))
                self.schedule(index)
        for index, value in ra.assignments:
            bound = _satisfied_prefix(self.families[index], value)
            front_a = self.assign_front[index]
            if bound > self.cursor[index] and (not front_a or bound > front_a[-1][1]):
                front_a.append((at, bound, ra_index))
                self.schedule(index)
        if ra.dynamic:
            effect = ra.effect
            assert effect is not None
            values = self.values
            changed = list(values)
            for assignment in effect.numeric:
                changed[assignment.var] = assignment.new_value(changed[assignment.var], values)
            done = self.done
            level = self.level
            for index in ra.dynamic:
                family = self.families[index]
                before = self.family_value[index]
                delta = family.expr.evaluate(changed) - before
                if delta <= 0 and index in ra.deferred:
                    continue  # its rated variant raises it once the rate is positive
                members = family.members
                for position in range(self.cursor[index], len(members)):
                    q = members[position]
                    if done[q] or level[q] <= nxt:
                        continue
                    gap = -(before + family.constants[position])
                    reps = _repetitions(gap, delta, family.stricts[position]) if delta > 0 else 1
                    if level[q] > at + reps:
                        level[q] = at + reps
                        self.supporter[q] = ra_index
                        self.repetitions[q] = reps
                        self.push(at + reps, q)

        for index, rate_family, rate_position in ra.rated:
            self.fire_rated(ra_index, at, nxt, index, rate_family, rate_position)

    def fire_rated(
        self, ra_index: int, at: int, nxt: int, index: int, rate_family: int, rate_position: int
    ) -> None:
        """A rated variant, applicable once its rate is positive: it raises the family by
        the rate's value in the state or, where the rate is not positive there, by the
        rate's first positive value its best constant increase reaches."""
        rate = self.family_value[rate_family] + self.families[rate_family].constants[rate_position]
        if rate <= 0:
            step = self.heuristic.best_delta[rate_family]
            # a rate raised only by effects measured in the state: one repetition, as
            # for any effect that might raise the family
            rate = rate + step * _repetitions(-rate, step, True) if step > 0 else INFINITY
        family = self.families[index]
        before = self.family_value[index]
        done = self.done
        level = self.level
        members = family.members
        for position in range(self.cursor[index], len(members)):
            q = members[position]
            if done[q] or level[q] <= nxt:
                continue
            gap = -(before + family.constants[position])
            reps = _repetitions(gap, rate, family.stricts[position])
            if level[q] > at + reps:
                level[q] = at + reps
                self.supporter[q] = ra_index
                self.repetitions[q] = reps
                self.push(at + reps, q)

    def reached(self, p: int, at: int) -> None:
        self.done[p] = True
        counter = self.counter
        for ra_index in self.heuristic.pre_of[p]:
            remaining = counter[ra_index] - 1
            counter[ra_index] = remaining
            if not remaining:
                self.fire(ra_index, at)

    def explore(self) -> bool:
        """Run the relaxation level by level until the goal is reached (True) or the
        queue runs dry (False: a relaxed dead end)."""
        n_props = self.n_props
        done = self.done
        level = self.level
        supporter = self.supporter
        counter = self.counter
        ra_level = self.ra_level
        ra_adds = self.ra_adds
        ra_numeric = self.ra_numeric
        pre_of = self.heuristic.pre_of
        family_of_prop = self.heuristic.family_of_prop
        families = self.families
        cursor = self.cursor
        scheduled = self.scheduled
        buckets = self.buckets
        levels_ahead = self.levels_ahead
        goal_prop = self.goal_prop
        current = 0
        bucket: list[int] = []
        next_bucket = buckets[1]
        following = 1
        following_unlisted = False  # next_bucket made here, its level not in levels_ahead yet
        position_in_bucket = 0
        while not done[goal_prop]:
            if position_in_bucket >= len(bucket):
                if following_unlisted:
                    if next_bucket:
                        heapq.heappush(levels_ahead, following)
                    else:
                        del buckets[following]
                if not levels_ahead:
                    return False
                current = heapq.heappop(levels_ahead)
                bucket = buckets.pop(current)
                bucket.sort()
                position_in_bucket = 0
                following = current + 1
                found = buckets.get(following)
                following_unlisted = found is None
                if found is None:
                    found = buckets[following] = []
                next_bucket = found
                continue
            p = bucket[position_in_bucket]
            position_in_bucket += 1
            if p >= n_props:
                index = p - n_props
                if scheduled[index] != current:
                    continue
                scheduled[index] = _UNREACHED
                position = cursor[index]
                members = families[index].members
                if position < len(members) and not done[members[position]]:
                    at, ra_index, reps = self.best_for(index, position)
                    if at <= current:
                        q = members[position]
                        if level[q] > current or supporter[q] < 0:
                            level[q] = current
                            supporter[q] = ra_index
                            self.repetitions[q] = reps
                        cursor[index] = position + 1
                        self.reached(q, current)
                self.schedule(index)
                continue
            if done[p] or current > level[p]:
                continue
            # reached(p, current) with fire() inlined: the hot loop of an evaluation
            done[p] = True
            nxt = current + 1
            for ra_index in pre_of[p]:
                remaining = counter[ra_index] - 1
                counter[ra_index] = remaining
                if not remaining:
                    ra_level[ra_index] = current
                    for q in ra_adds[ra_index]:
                        if level[q] > nxt:
                            level[q] = nxt
                            next_bucket.append(q)
                    if ra_numeric[ra_index]:
                        self.fire_numeric(ra_index, current, nxt)
            family_index = family_of_prop[p]
            if family_index >= 0:
                self.schedule(family_index)
        return True


def _satisfied_prefix(family: _Family, value: float) -> int:
    """How many members (from the easiest) hold when the family's expression equals ``value``."""
    if math.isnan(value):
        return 0
    bound = bisect.bisect_right(family.thresholds, value)
    # at equality only the non-strict members hold; they sort before the strict ones
    while bound > 0 and family.thresholds[bound - 1] == value and family.stricts[bound - 1]:
        bound -= 1
    return bound


def _constant_delta(family: _Family, effect: GroundEffect) -> float | None:
    """Exact change of a linear family's expression per application, or None."""
    expr = family.expr
    if not family.linear or not isinstance(expr, Linear):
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


def assignments_or_dynamic(
    assignments: list[tuple[int, float]], dynamic: list[int]
) -> list[int]:
    """The families raised other than by a constant increase (they may be replenished)."""
    return [index for index, _ in assignments] + dynamic


def _linear_change(family: _Family, effect: GroundEffect) -> Linear | None:
    """The change of a linear family's expression per application as a linear expression
    of the state before (``increase``/``decrease`` by linear amounts only), or None."""
    expr = family.expr
    if not isinstance(expr, Linear):
        return None
    weights = dict(expr.terms)
    change: dict[int, float] = {}
    constant = 0.0
    for assignment in effect.numeric:
        weight = weights.get(assignment.var)
        if weight is None:
            continue
        if assignment.op not in ("increase", "decrease"):
            return None
        amount = linearize(assignment.expr)
        if amount is None:
            return None
        sign = weight if assignment.op == "increase" else -weight
        constant += sign * amount.constant
        for var, w in amount.terms:
            change[var] = change.get(var, 0.0) + sign * w
    terms = tuple(sorted((v, w) for v, w in change.items() if w != 0.0))
    return Linear(terms, constant)


def _constant_assignment(family: _Family, effect: GroundEffect) -> float | None:
    """The family's value after ``assign x c`` when the family is ``w·x``, else None."""
    if family.single_var < 0:
        return None
    relevant = [a for a in effect.numeric if a.var == family.single_var]
    if len(relevant) != 1:
        return None
    (assignment,) = relevant
    if assignment.op != "assign" or not isinstance(assignment.expr, Const):
        return None
    return family.weight * assignment.expr.value


def _repetitions(gap: float, delta: float, strict: bool) -> int:
    if not math.isfinite(gap) or not math.isfinite(delta) or delta <= 0:
        return 1
    ratio = gap / delta
    if strict:
        return max(1, math.floor(ratio + _EPSILON) + 1)
    return max(1, math.ceil(ratio - _EPSILON))
