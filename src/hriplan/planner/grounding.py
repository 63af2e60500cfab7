"""Grounding by relaxed reachability (Fast Downward translator style).

Phases, each a plain function of its input:

1. normalise every action precondition to DNF (``exists`` → extra variables);
   each (action, disjunct) is a Datalog rule whose body is its positive atoms;
2. fixpoint: starting from the initial atoms (and ``may_become_true``), a new
   atom triggers the rules that mention its predicate, joined with the atoms
   already reached through hash indexes keyed by the bound argument positions;
   each new rule instance adds the atoms of its (statically possible) add effects;
3. instantiate the reached rule instances: static predicates and static numeric
   fluents are folded into constants, negative literals on unreachable atoms are
   dropped, numeric conditions become ``expr op 0`` over variable slots;
4. relevance: facts and numeric variables no condition (or goal) depends on are
   removed from the state, and actions left without any effect are dropped.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from hriplan.errors import UnsupportedFeatureError
from hriplan.pddl.model import (
    Atom,
    AtomEffect,
    BinaryOp,
    Comparison,
    Domain,
    Expression,
    FluentRef,
    Negate,
    Number,
    NumericEffect,
    Problem,
    TypedName,
    is_variable,
)
from hriplan.pddl.typing_index import (
    TypeHierarchy,
    objects_by_type,
    objects_of_types,
    problem_objects,
)
from hriplan.planner.normalize import (
    AtomLiteral,
    Conjunct,
    EqualityLiteral,
    FlatEffect,
    NumericLiteral,
    flatten_effect,
    substitute_atom,
    to_dnf,
)
from hriplan.planner.task import (
    Binary,
    Const,
    GroundAction,
    GroundConjunction,
    GroundEffect,
    GroundTask,
    Linear,
    NumericAssignment,
    NumericCondition,
    NumExpr,
    State,
    SuccessorGenerator,
    Var,
    make_action,
    simplify,
)

_TIME_CHECK_EVERY = 512


# ------------------------------------------------------------------ lifted setup


class LiftedContext:
    """What grounding needs to know about a domain + problem before any join."""

    def __init__(
        self,
        domain: Domain,
        problem: Problem,
        may_become_true: Iterable[Atom] = (),
        fluent_predicates: Iterable[str] = (),
    ) -> None:
        self.domain = domain
        self.problem = problem
        hierarchy = TypeHierarchy(domain.types)
        self.by_type = objects_by_type(hierarchy, problem_objects(domain, problem))
        self.may_become_true = tuple(dict.fromkeys(may_become_true))
        self.flat_effects = {a.name: flatten_effect(a.effect) for a in domain.actions}
        fluent_preds: dict[str, None] = {}
        fluent_functions: dict[str, None] = {}
        for effects in self.flat_effects.values():
            for flat in effects:
                if isinstance(flat.effect, AtomEffect):
                    fluent_preds[flat.effect.atom.predicate] = None
                else:
                    fluent_functions[flat.effect.fluent.function] = None
        for atom in self.may_become_true:
            fluent_preds[atom.predicate] = None
        for name in fluent_predicates:
            fluent_preds[name] = None
        self.fluent_predicates = frozenset(fluent_preds)
        self.fluent_functions = frozenset(fluent_functions)
        static_atoms: dict[Atom, None] = {}
        fluent_init: dict[Atom, None] = {}
        for atom in problem.init_atoms:
            if atom.predicate in self.fluent_predicates:
                fluent_init[atom] = None
            else:
                static_atoms[atom] = None
        self.static_atoms = static_atoms
        self.fluent_init = tuple(fluent_init)
        self.initial_values: dict[FluentRef, float] = {}
        self.static_values: dict[FluentRef, float] = {}
        for init in problem.init_numeric:
            if init.fluent.function in self.fluent_functions:
                self.initial_values[init.fluent] = init.value
            else:
                self.static_values[init.fluent] = init.value
        self.static_predicates = frozenset(
            p.name for p in domain.predicates if p.name not in self.fluent_predicates
        ) | frozenset(a.predicate for a in static_atoms)

    def objects_of(self, types: Sequence[str]) -> tuple[str, ...]:
        return objects_of_types(self.by_type, types)

    def is_static_atom(self, atom: Atom) -> bool:
        return atom.predicate not in self.fluent_predicates

    def expression_is_static(self, expr: Expression) -> bool:
        if isinstance(expr, Number):
            return True
        if isinstance(expr, FluentRef):
            return expr.function not in self.fluent_functions
        if isinstance(expr, BinaryOp):
            return self.expression_is_static(expr.left) and self.expression_is_static(expr.right)
        return self.expression_is_static(expr.operand)

    def literal_is_static(self, literal: AtomLiteral | EqualityLiteral | NumericLiteral) -> bool:
        if isinstance(literal, AtomLiteral):
            return self.is_static_atom(literal.atom)
        if isinstance(literal, EqualityLiteral):
            return True
        cmp = literal.comparison
        return self.expression_is_static(cmp.left) and self.expression_is_static(cmp.right)

    def static_literal_holds(
        self, literal: AtomLiteral | EqualityLiteral | NumericLiteral, mapping: dict[str, str]
    ) -> bool:
        """Truth of a static literal under a complete binding."""
        if isinstance(literal, AtomLiteral):
            atom = substitute_atom(literal.atom, mapping)
            return (atom in self.static_atoms) == literal.positive
        if isinstance(literal, EqualityLiteral):
            left = mapping.get(literal.left, literal.left)
            right = mapping.get(literal.right, literal.right)
            return (left == right) == literal.positive
        cmp = literal.comparison
        left = evaluate_static(cmp.left, mapping, self.static_values)
        right = evaluate_static(cmp.right, mapping, self.static_values)
        return compare(cmp.op, left, right)


def evaluate_static(
    expr: Expression, mapping: dict[str, str], values: dict[FluentRef, float]
) -> float:
    """Value of a static expression (NaN when a fluent is undefined)."""
    if isinstance(expr, Number):
        return expr.value
    if isinstance(expr, FluentRef):
        ref = FluentRef(expr.function, tuple(mapping.get(a, a) for a in expr.args))
        return values.get(ref, math.nan)
    if isinstance(expr, Negate):
        return -evaluate_static(expr.operand, mapping, values)
    a = evaluate_static(expr.left, mapping, values)
    b = evaluate_static(expr.right, mapping, values)
    if expr.op == "+":
        return a + b
    if expr.op == "-":
        return a - b
    if expr.op == "*":
        return a * b
    return a / b if b != 0 else math.nan


def compare(op: str, left: float, right: float) -> bool:
    if op == "<":
        return left < right
    if op == "<=":
        return left <= right
    if op == "=":
        return left == right
    if op == ">=":
        return left >= right
    return left > right


# ------------------------------------------------------------------- the rules


@dataclass(slots=True)
class _JoinStep:
    predicate: str
    key_positions: tuple[int, ...]
    key_terms: tuple[str, ...]
    bind_positions: tuple[tuple[int, str], ...]
    check_positions: tuple[tuple[int, str], ...]


@dataclass(slots=True)
class Rule:
    """One (action, precondition disjunct) as a Datalog rule."""

    index: int
    action_index: int
    conjunct: Conjunct
    variables: tuple[TypedName, ...]
    body: tuple[Atom, ...]
    static_filters: tuple[AtomLiteral | EqualityLiteral | NumericLiteral, ...]
    type_sets: dict[str, frozenset[str]]
    has_fluent_body: bool
    plans: dict[int, tuple[list[_JoinStep], tuple[TypedName, ...]]] = field(default_factory=dict)


def _plan_join(
    body: Sequence[Atom], start: int, variables: Sequence[TypedName], static: Sequence[bool]
) -> tuple[list[_JoinStep], tuple[TypedName, ...]]:
    """Join order for ``body`` after atom ``start`` (-1: none) is bound: most-bound first."""
    bound: set[str] = set()
    remaining = [i for i in range(len(body)) if i != start]
    if start >= 0:
        bound.update(t for t in body[start].args if is_variable(t))
    steps: list[_JoinStep] = []
    while remaining:
        best = max(
            remaining,
            key=lambda i: (
                sum(1 for t in body[i].args if not is_variable(t) or t in bound),
                static[i],
                -i,
            ),
        )
        remaining.remove(best)
        atom = body[best]
        key_positions: list[int] = []
        key_terms: list[str] = []
        binds: list[tuple[int, str]] = []
        checks: list[tuple[int, str]] = []
        newly: set[str] = set()
        for pos, term in enumerate(atom.args):
            if not is_variable(term) or term in bound:
                key_positions.append(pos)
                key_terms.append(term)
            elif term in newly:
                checks.append((pos, term))
            else:
                binds.append((pos, term))
                newly.add(term)
        bound |= newly
        steps.append(
            _JoinStep(atom.predicate, tuple(key_positions), tuple(key_terms), tuple(binds), tuple(checks))
        )
    free = tuple(v for v in variables if v.name not in bound)
    return steps, free


class _Reachability:
    """The fixpoint over atoms and rule instances."""

    def __init__(self, ctx: LiftedContext, deadline: float | None) -> None:
        self.ctx = ctx
        self.deadline = deadline
        self.atoms_of: dict[str, list[tuple[str, ...]]] = {}
        self.reached: set[Atom] = set()
        self.queue: list[Atom] = []
        self.indexes: dict[str, dict[tuple[int, ...], dict[tuple[str, ...], list[tuple[str, ...]]]]] = {}
        self.rules: list[Rule] = []
        self.triggers: dict[str, list[tuple[Rule, int]]] = {}
        self.instances: dict[tuple[int, tuple[str, ...]], None] = {}
        self.effect_dnfs: dict[tuple[str, int], list[Conjunct]] = {}

    # -- atoms and indexes
    def add_atom(self, atom: Atom) -> None:
        if atom in self.reached:
            return
        self.reached.add(atom)
        self.queue.append(atom)
        args = atom.args
        self.atoms_of.setdefault(atom.predicate, []).append(args)
        for positions, table in self.indexes.get(atom.predicate, {}).items():
            table.setdefault(tuple(args[p] for p in positions), []).append(args)

    def lookup(self, predicate: str, positions: tuple[int, ...], key: tuple[str, ...]) -> list[tuple[str, ...]]:
        if not positions:
            return self.atoms_of.get(predicate, [])
        per_pred = self.indexes.setdefault(predicate, {})
        table = per_pred.get(positions)
        if table is None:
            table = {}
            for args in self.atoms_of.get(predicate, []):
                table.setdefault(tuple(args[p] for p in positions), []).append(args)
            per_pred[positions] = table
        return table.get(key, [])

    # -- rules
    def build_rules(self) -> None:
        ctx = self.ctx
        for action_index, action in enumerate(ctx.domain.actions):
            conjuncts = to_dnf(action.precondition, ctx.objects_of, existential_variables=True)
            for conj in conjuncts:
                variables = action.parameters + conj.variables
                body = tuple(
                    lit.atom for lit in conj.literals if isinstance(lit, AtomLiteral) and lit.positive
                )
                static_filters = tuple(
                    lit
                    for lit in conj.literals
                    if ctx.literal_is_static(lit) and not (isinstance(lit, AtomLiteral) and lit.positive)
                )
                type_sets = {
                    v.name: frozenset(ctx.objects_of(v.types))
                    for v in variables
                    if v.types != ("object",)
                }
                has_fluent = any(not ctx.is_static_atom(a) for a in body)
                rule = Rule(
                    len(self.rules), action_index, conj, variables, body, static_filters,
                    type_sets, has_fluent,
                )
                static_flags = [ctx.is_static_atom(a) for a in body]
                if has_fluent:
                    for pos, atom in enumerate(body):
                        if not static_flags[pos]:
                            rule.plans[pos] = _plan_join(body, pos, variables, static_flags)
                            self.triggers.setdefault(atom.predicate, []).append((rule, pos))
                else:
                    rule.plans[-1] = _plan_join(body, -1, variables, static_flags)
                self.rules.append(rule)

    def run(self) -> None:
        ctx = self.ctx
        for atom in ctx.static_atoms:
            self.add_atom(atom)
        self.queue.clear()
        self.build_rules()
        for atom in ctx.fluent_init:
            self.add_atom(atom)
        for atom in ctx.may_become_true:
            self.add_atom(atom)
        for rule in self.rules:
            if not rule.has_fluent_body:
                self.join(rule, -1, {})
        position = 0
        while position < len(self.queue):
            atom = self.queue[position]
            position += 1
            if position % _TIME_CHECK_EVERY == 0:
                self.check_time()
            for rule, body_pos in self.triggers.get(atom.predicate, ()):
                binding = _unify(rule.body[body_pos], atom)
                if binding is not None:
                    self.join(rule, body_pos, binding)

    def check_time(self) -> None:
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise TimeoutError("grounding timed out")

    def join(self, rule: Rule, start: int, binding: dict[str, str]) -> None:
        steps, free = rule.plans[start]
        self._join_from(rule, steps, 0, free, binding)

    def _join_from(
        self,
        rule: Rule,
        steps: list[_JoinStep],
        depth: int,
        free: tuple[TypedName, ...],
        binding: dict[str, str],
    ) -> None:
        if depth == len(steps):
            self._complete(rule, free, binding)
            return
        step = steps[depth]
        key = tuple(binding.get(t, t) for t in step.key_terms)
        for args in self.lookup(step.predicate, step.key_positions, key):
            extended = dict(binding)
            for pos, var in step.bind_positions:
                extended[var] = args[pos]
            if step.check_positions and any(extended[var] != args[pos] for pos, var in step.check_positions):
                continue
            self._join_from(rule, steps, depth + 1, free, extended)

    def _complete(self, rule: Rule, free: tuple[TypedName, ...], binding: dict[str, str]) -> None:
        if free:
            domains = [self.ctx.objects_of(v.types) for v in free]
            for combo in itertools.product(*domains):
                extended = dict(binding)
                for var, obj in zip(free, combo, strict=True):
                    extended[var.name] = obj
                self._instance(rule, extended)
        else:
            self._instance(rule, binding)

    def _instance(self, rule: Rule, binding: dict[str, str]) -> None:
        for var, allowed in rule.type_sets.items():
            if binding[var] not in allowed:
                return
        key = (rule.index, tuple(binding[v.name] for v in rule.variables))
        if key in self.instances:
            return
        ctx = self.ctx
        for literal in rule.static_filters:
            if not ctx.static_literal_holds(literal, binding):
                return
        self.instances[key] = None
        action = ctx.domain.actions[rule.action_index]
        for effect_index, flat in enumerate(ctx.flat_effects[action.name]):
            eff = flat.effect
            if not isinstance(eff, AtomEffect) or not eff.positive:
                continue
            for mapping in _forall_bindings(ctx, flat, binding):
                if self._statically_possible(action.name, effect_index, flat, mapping):
                    self.add_atom(substitute_atom(eff.atom, mapping))

    def effect_dnf(self, action_name: str, effect_index: int, flat: FlatEffect) -> list[Conjunct]:
        key = (action_name, effect_index)
        dnf = self.effect_dnfs.get(key)
        if dnf is None:
            dnf = to_dnf(flat.condition, self.ctx.objects_of)
            self.effect_dnfs[key] = dnf
        return dnf

    def _statically_possible(
        self, action_name: str, effect_index: int, flat: FlatEffect, mapping: dict[str, str]
    ) -> bool:
        ctx = self.ctx
        for conj in self.effect_dnf(action_name, effect_index, flat):
            if all(
                ctx.static_literal_holds(lit, mapping)
                for lit in conj.literals
                if ctx.literal_is_static(lit)
            ):
                return True
        return False


def _unify(pattern: Atom, atom: Atom) -> dict[str, str] | None:
    binding: dict[str, str] = {}
    for term, value in zip(pattern.args, atom.args, strict=True):
        if is_variable(term):
            bound = binding.get(term)
            if bound is None:
                binding[term] = value
            elif bound != value:
                return None
        elif term != value:
            return None
    return binding


def _forall_bindings(
    ctx: LiftedContext, flat: FlatEffect, binding: dict[str, str]
) -> Iterable[dict[str, str]]:
    if not flat.variables:
        return (binding,)
    domains = [ctx.objects_of(v.types) for v in flat.variables]
    result = []
    for combo in itertools.product(*domains):
        extended = dict(binding)
        for var, obj in zip(flat.variables, combo, strict=True):
            extended[var.name] = obj
        result.append(extended)
    return result


# -------------------------------------------------------------- instantiation


@dataclass(slots=True)
class _Conj:
    positive: list[int]
    negative: list[int]
    numeric: list[tuple[NumExpr, str]]


@dataclass(slots=True)
class _Effect:
    condition: list[_Conj] | None
    add: list[int] = field(default_factory=list)
    delete: list[int] = field(default_factory=list)
    numeric: list[tuple[int, str, NumExpr]] = field(default_factory=list)


@dataclass(slots=True)
class _Action:
    name: str
    args: tuple[str, ...]
    pre: _Conj
    effects: list[_Effect]
    cost: float


class _Undefined(Exception):
    """A static fluent without a value: the construct using it can never apply."""


_UNDEFINED = object()


def _expression_variables(construct: Expression | Comparison) -> list[str]:
    if isinstance(construct, Comparison):
        return _expression_variables(construct.left) + _expression_variables(construct.right)
    if isinstance(construct, Number):
        return []
    if isinstance(construct, FluentRef):
        return [a for a in construct.args if is_variable(a)]
    if isinstance(construct, Negate):
        return _expression_variables(construct.operand)
    return _expression_variables(construct.left) + _expression_variables(construct.right)


class _Instantiator:
    def __init__(self, ctx: LiftedContext, reach: _Reachability) -> None:
        self.ctx = ctx
        self.reach = reach
        self.fact_ids: dict[Atom, int] = {}
        for atom in reach.queue:
            if not ctx.is_static_atom(atom):
                self.fact_ids[atom] = len(self.fact_ids)
        self.var_ids: dict[FluentRef, int] = {}
        self._variables_of: dict[int, tuple[str, ...]] = {}
        self._cache: dict[tuple[int, tuple[str, ...]], object] = {}

    def _key(self, construct: Expression | Comparison, mapping: dict[str, str]) -> tuple[int, tuple[str, ...]]:
        ident = id(construct)
        names = self._variables_of.get(ident)
        if names is None:
            names = tuple(dict.fromkeys(_expression_variables(construct)))
            self._variables_of[ident] = names
        return ident, tuple(mapping.get(n, n) for n in names)

    def cached_expression(self, expr: Expression, mapping: dict[str, str]) -> NumExpr:
        key = self._key(expr, mapping)
        hit = self._cache.get(key)
        if hit is None:
            try:
                hit = self.expression(expr, mapping)
            except _Undefined:
                hit = _UNDEFINED
            self._cache[key] = hit
        if hit is _UNDEFINED:
            raise _Undefined
        return hit  # type: ignore[return-value]

    def cached_comparison(self, cmp: Comparison, mapping: dict[str, str]) -> tuple[NumExpr, str] | bool:
        key = self._key(cmp, mapping)
        hit = self._cache.get(key)
        if hit is None:
            try:
                hit = self.comparison(cmp, mapping)
            except _Undefined:
                hit = _UNDEFINED
            self._cache[key] = hit
        if hit is _UNDEFINED:
            raise _Undefined
        return hit  # type: ignore[return-value]

    def var(self, ref: FluentRef) -> int:
        index = self.var_ids.get(ref)
        if index is None:
            index = len(self.var_ids)
            self.var_ids[ref] = index
        return index

    def expression(self, expr: Expression, mapping: dict[str, str]) -> NumExpr:
        if isinstance(expr, Number):
            return Const(expr.value)
        if isinstance(expr, FluentRef):
            ref = FluentRef(expr.function, tuple(mapping.get(a, a) for a in expr.args))
            if ref.function in self.ctx.fluent_functions:
                return Var(self.var(ref))
            value = self.ctx.static_values.get(ref)
            if value is None:
                raise _Undefined
            return Const(value)
        if isinstance(expr, Negate):
            return simplify(Binary("-", Const(0.0), self.expression(expr.operand, mapping)))
        return simplify(
            Binary(expr.op, self.expression(expr.left, mapping), self.expression(expr.right, mapping))
        )

    def comparison(self, cmp: Comparison, mapping: dict[str, str]) -> tuple[NumExpr, str] | bool:
        left = self.expression(cmp.left, mapping)
        right = self.expression(cmp.right, mapping)
        if cmp.op in ("<", "<="):
            expr = simplify(Binary("-", right, left))
            op = ">" if cmp.op == "<" else ">="
        else:
            expr = simplify(Binary("-", left, right))
            op = {">": ">", ">=": ">=", "=": "=="}[cmp.op]
        if isinstance(expr, Const):
            value = expr.value
            if op == ">=":
                return value >= 0
            if op == ">":
                return value > 0
            return value == 0
        return expr, op

    def conjunct(self, conj: Conjunct, mapping: dict[str, str]) -> _Conj | None:
        """The ground conjunction, or None when it is statically false."""
        ctx = self.ctx
        result = _Conj([], [], [])
        try:
            for lit in conj.literals:
                if isinstance(lit, AtomLiteral):
                    atom = substitute_atom(lit.atom, mapping)
                    if ctx.is_static_atom(atom):
                        if (atom in ctx.static_atoms) != lit.positive:
                            return None
                        continue
                    index = self.fact_ids.get(atom)
                    if index is None:
                        if lit.positive:
                            return None
                        continue
                    (result.positive if lit.positive else result.negative).append(index)
                elif isinstance(lit, EqualityLiteral):
                    if not ctx.static_literal_holds(lit, mapping):
                        return None
                else:
                    outcome = self.cached_comparison(lit.comparison, mapping)
                    if outcome is False:
                        return None
                    if outcome is not True:
                        assert not isinstance(outcome, bool)
                        result.numeric.append(outcome)
        except _Undefined:
            return None
        if set(result.positive) & set(result.negative):
            return None
        return result

    def action(self, rule: Rule, args: tuple[str, ...]) -> _Action | None:
        ctx = self.ctx
        action = ctx.domain.actions[rule.action_index]
        mapping = {v.name: obj for v, obj in zip(rule.variables, args, strict=True)}
        pre = self.conjunct(rule.conjunct, mapping)
        if pre is None:
            return None
        unconditional = _Effect(None)
        conditional: dict[tuple[object, ...], _Effect] = {}
        cost = 1.0
        try:
            for effect_index, flat in enumerate(ctx.flat_effects[action.name]):
                dnf = self.reach.effect_dnf(action.name, effect_index, flat)
                for inner in _forall_bindings(ctx, flat, mapping):
                    target = self._effect_target(dnf, inner, unconditional, conditional)
                    if target is None:
                        continue
                    eff = flat.effect
                    if isinstance(eff, AtomEffect):
                        atom = substitute_atom(eff.atom, inner)
                        index = self.fact_ids.get(atom)
                        if index is not None:
                            (target.add if eff.positive else target.delete).append(index)
                    else:
                        self._numeric_effect(eff, inner, target)
                        if (
                            target is unconditional
                            and eff.fluent.function == "total-cost"
                            and eff.op == "increase"
                        ):
                            value = self.cached_expression(eff.value, inner)
                            if isinstance(value, Const):
                                cost = value.value
        except _Undefined:
            return None
        effects = [unconditional, *conditional.values()]
        name_args = tuple(mapping[p.name] for p in action.parameters)
        return _Action(action.name, name_args, pre, effects, cost)

    def _effect_target(
        self,
        dnf: list[Conjunct],
        mapping: dict[str, str],
        unconditional: _Effect,
        conditional: dict[tuple[object, ...], _Effect],
    ) -> _Effect | None:
        if len(dnf) == 1 and not dnf[0].literals:
            return unconditional
        ground: list[_Conj] = []
        for conj in dnf:
            g = self.conjunct(conj, mapping)
            if g is None:
                continue
            if not g.positive and not g.negative and not g.numeric:
                return unconditional
            ground.append(g)
        if not ground:
            return None
        key = tuple(
            (tuple(sorted(g.positive)), tuple(sorted(g.negative)), tuple(g.numeric)) for g in ground
        )
        target = conditional.get(key)
        if target is None:
            target = _Effect(ground)
            conditional[key] = target
        return target

    def _numeric_effect(self, eff: NumericEffect, mapping: dict[str, str], target: _Effect) -> None:
        ref = FluentRef(eff.fluent.function, tuple(mapping.get(a, a) for a in eff.fluent.args))
        value = self.cached_expression(eff.value, mapping)
        target.numeric.append((self.var(ref), eff.op, value))

    def goal(self) -> list[_Conj]:
        ctx = self.ctx
        result = []
        for conj in to_dnf(ctx.problem.goal, ctx.objects_of):
            g = self.conjunct(conj, {})
            if g is not None:
                result.append(g)
        return result


# ------------------------------------------------------------------ relevance


def _expr_vars(expr: NumExpr) -> tuple[int, ...]:
    return expr.variables()


def _remap_expr(expr: NumExpr, remap: dict[int, int]) -> NumExpr:
    if isinstance(expr, Const):
        return expr
    if isinstance(expr, Var):
        return Var(remap[expr.index])
    if isinstance(expr, Linear):
        return Linear(tuple((remap[v], w) for v, w in expr.terms), expr.constant)
    return Binary(expr.op, _remap_expr(expr.left, remap), _remap_expr(expr.right, remap))


def _finish(ctx: LiftedContext, inst: _Instantiator, actions: list[_Action], goal: list[_Conj]) -> GroundTask:
    relevant_facts: set[int] = set()
    relevant_vars: set[int] = set()

    def note(conj: _Conj) -> None:
        relevant_facts.update(conj.positive)
        relevant_facts.update(conj.negative)
        for expr, _ in conj.numeric:
            relevant_vars.update(_expr_vars(expr))

    for conj in goal:
        note(conj)
    for action in actions:
        note(action.pre)
        for eff in action.effects:
            for conj in eff.condition or ():
                note(conj)
    changed = True
    while changed:
        changed = False
        for action in actions:
            for eff in action.effects:
                for var, _, expr in eff.numeric:
                    if var in relevant_vars:
                        for used in _expr_vars(expr):
                            if used not in relevant_vars:
                                relevant_vars.add(used)
                                changed = True

    fact_atoms = list(inst.fact_ids)
    kept_facts = [i for i in range(len(fact_atoms)) if i in relevant_facts]
    fact_remap = {old: new for new, old in enumerate(kept_facts)}
    var_refs = list(inst.var_ids)
    kept_vars = [i for i in range(len(var_refs)) if i in relevant_vars]
    var_remap = {old: new for new, old in enumerate(kept_vars)}

    def conjunction(conj: _Conj) -> GroundConjunction:
        return GroundConjunction.make(
            (fact_remap[f] for f in conj.positive),
            (fact_remap[f] for f in conj.negative),
            (NumericCondition(_remap_expr(e, var_remap), op) for e, op in conj.numeric),  # type: ignore[arg-type]
        )

    def effect(eff: _Effect, condition: Sequence[GroundConjunction]) -> GroundEffect | None:
        adds = [fact_remap[f] for f in eff.add if f in fact_remap]
        dels = [fact_remap[f] for f in eff.delete if f in fact_remap]
        numeric = [
            NumericAssignment(var_remap[v], op, _remap_expr(e, var_remap))  # type: ignore[arg-type]
            for v, op, e in eff.numeric
            if v in var_remap
        ]
        if not adds and not dels and not numeric:
            return None
        return GroundEffect.make(condition, adds, dels, numeric)

    ground_actions: dict[GroundAction, None] = {}
    empty = GroundEffect.make((), (), (), ())
    for action in actions:
        pre = conjunction(action.pre)
        main = effect(action.effects[0], ())
        conditional = []
        for eff in action.effects[1:]:
            assert eff.condition is not None
            made = effect(eff, tuple(conjunction(c) for c in eff.condition))
            if made is not None:
                conditional.append(made)
        if main is None and not conditional:
            continue
        ground_actions[
            make_action(action.name, action.args, pre, main or empty, conditional, action.cost)
        ] = None

    facts = tuple(fact_atoms[i] for i in kept_facts)
    fluents = tuple(var_refs[i] for i in kept_vars)
    init_facts = 0
    for atom in ctx.fluent_init:
        index = inst.fact_ids.get(atom)
        if index is not None and index in fact_remap:
            init_facts |= 1 << fact_remap[index]
    init_values = tuple(ctx.initial_values.get(ref, math.nan) for ref in fluents)
    action_tuple = tuple(ground_actions)
    return GroundTask(
        facts=facts,
        variables=fluents,
        actions=action_tuple,
        init=State(init_facts, init_values),
        goal=tuple(dict.fromkeys(conjunction(c) for c in goal)),
        static_atoms=frozenset(ctx.static_atoms),
        static_predicates=ctx.static_predicates,
        irrelevant_atoms=frozenset(fact_atoms[i] for i in range(len(fact_atoms)) if i not in fact_remap),
        irrelevant_fluents=frozenset(var_refs[i] for i in range(len(var_refs)) if i not in var_remap),
        static_values=dict(ctx.static_values),
        fact_ids={atom: i for i, atom in enumerate(facts)},
        variable_ids={ref: i for i, ref in enumerate(fluents)},
        successors=SuccessorGenerator(action_tuple),
    )


# ------------------------------------------------------------------- public


def reachable_instances(
    domain: Domain,
    problem: Problem,
    *,
    may_become_true: Iterable[Atom] = (),
    fluent_predicates: Iterable[str] = (),
    deadline: float | None = None,
) -> tuple[LiftedContext, _Reachability]:
    """Run the reachability fixpoint only (exposed for tests and profiling)."""
    ctx = LiftedContext(domain, problem, may_become_true, fluent_predicates)
    reach = _Reachability(ctx, deadline)
    reach.run()
    return ctx, reach


def ground(
    domain: Domain,
    problem: Problem,
    *,
    may_become_true: Iterable[Atom] = (),
    fluent_predicates: Iterable[str] = (),
    deadline: float | None = None,
) -> GroundTask:
    """Ground ``problem`` of ``domain`` into an integer :class:`GroundTask`.

    ``may_become_true``: atoms external events may make true later (the executor
    overwrites sensed facts and replans from there); they count as reachable and
    their predicates as fluent, so the actions needing them are kept.
    ``fluent_predicates``: predicates to keep in the state even if no action
    changes them. ``deadline``: a ``time.monotonic()`` instant; past it,
    :class:`TimeoutError` is raised.
    """
    ctx, reach = reachable_instances(
        domain,
        problem,
        may_become_true=may_become_true,
        fluent_predicates=fluent_predicates,
        deadline=deadline,
    )
    inst = _Instantiator(ctx, reach)
    actions: list[_Action] = []
    for count, (rule_index, args) in enumerate(reach.instances):
        if count % _TIME_CHECK_EVERY == 0:
            reach.check_time()
        made = inst.action(reach.rules[rule_index], args)
        if made is not None:
            actions.append(made)
    goal = inst.goal()
    return _finish(ctx, inst, actions, goal)


__all__ = ["LiftedContext", "UnsupportedFeatureError", "ground", "reachable_instances"]
