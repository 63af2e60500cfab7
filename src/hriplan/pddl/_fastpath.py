"""The optimistic fast path of the PDDL reader: well-formed files without surprises.

The whole (lower-cased, comment-free) text is split once into a tree of plain
lists and strings: no per-token objects, no positions. Builders as strict as
the checked reader (:mod:`hriplan.pddl.parser`) but flat, with no error
messages, walk it into the same model objects. The first thing that would make
the checked reader raise an error or give a warning -- or anything merely
unusual -- raises :class:`Fallback`, and the caller parses the text again with
the checked reader, so every diagnostic comes from the one proven place.

Positions are needed only for an action's location; they are found again from
the text with one regex (character offsets turned into line:col).
"""

from __future__ import annotations

import math
import re
import threading
from collections import OrderedDict, deque
from collections.abc import Callable, Sequence
from dataclasses import fields
from itertools import compress, repeat
from operator import eq, itemgetter, not_
from typing import Any, NoReturn, TypeAlias, TypeVar

from hriplan.pddl._syntax import (
    _ACTION_KEYS,
    _ARITHMETIC,
    _ASSIGNS,
    _COMPARISONS,
    _CONNECTIVES,
    _DOMAIN_SECTIONS,
    _NUMBER_RE,
    _PROBLEM_SECTIONS,
    _PROBLEM_UNSUPPORTED,
    _REQUIREMENT_FEATURES,
    _UNSUPPORTED_SECTIONS,
    MAX_DEPTH,
    TOTAL_COST,
    TOTAL_TIME,
)
from hriplan.pddl.model import (
    NUMBER_TYPE,
    OBJECT_TYPE,
    TRUE,
    Action,
    And,
    AndEffect,
    Atom,
    AtomEffect,
    BinaryOp,
    Comparison,
    Condition,
    ConditionalEffect,
    Domain,
    Effect,
    Equals,
    Exists,
    Expression,
    FluentRef,
    Forall,
    ForallEffect,
    FunctionDef,
    Imply,
    Metric,
    Negate,
    Not,
    Number,
    NumericEffect,
    NumericInit,
    Or,
    PredicateDef,
    Problem,
    SourceLocation,
    TypeDef,
    TypedName,
)
from hriplan.pddl.typing_index import TypeHierarchy

__all__ = ["Fallback", "fast_domain", "fast_problem"]

# A node of the plain tree: a symbol or a list of nodes.
_Node: TypeAlias = Any
_Scope: TypeAlias = dict[str, tuple[str, ...]]
_M = TypeVar("_M")

_COMMENT_RE = re.compile(r";[^\n]*")
# A token such as '-object' (a missing space, which warns); '-1' and '-.5' are numbers.
_GLUED_DASH_RE = re.compile(r"-(?=[^\s()\d.])(?<=[\s(]-)")  # '-' first: a fast scan
# Cheap early looks at what the builder would find late (false alarms only cost speed).
_REQUIREMENTS_RE = re.compile(r"\(\s*:requirements([^()]*)\)")
_NEGATIVE_PRECONDITION_RE = re.compile(r":precondition[^:]*?\(\s*not(?![^\s()])")
# The '(' of an action section: '(' then (after blanks) the whole token ':action'.
# The keyword of an action section (its '(' is looked for backwards from there).
_ACTION_RE = re.compile(r":action(?![^\s()])")
_OBJECT_TYPES = (OBJECT_TYPE,)
_SIGNS = frozenset("+-.")  # with a decimal digit, how a number starts
# Heads the checked reader reads as connectives or operators before it looks for a
# predicate or function of that name: such names are left to it.
_RESERVED = _CONNECTIVES | _COMPARISONS | _ASSIGNS | _ARITHMETIC


class Fallback(Exception):
    """The fast path met something it leaves to the checked reader."""


def _fallback() -> NoReturn:
    raise Fallback


def _tree(text: str) -> list[_Node]:
    """The top-level forms of lower-cased ``text`` as nested lists of strings."""
    top: list[_Node] = []
    items = top
    stack: list[list[_Node]] = []
    push = stack.append
    pop = stack.pop
    for token in text.replace("(", " ( ").replace(")", " ) ").split():
        if token == "(":
            node: list[_Node] = []
            items.append(node)
            push(items)
            items = node
            if len(stack) > MAX_DEPTH:
                _fallback()
        elif token == ")":
            if not stack:
                _fallback()
            items = pop()
        else:
            items.append(token)
    if stack:
        _fallback()
    return top


def _is_number(text: str) -> bool:
    first = text[0]  # the regex's \d is any Unicode decimal digit, as isdecimal
    return (first in "+-." or first.isdecimal()) and _NUMBER_RE.fullmatch(text) is not None


def _name(node: _Node) -> str:
    """A name that is not a variable, a number, a keyword or ``-``."""
    if type(node) is not str or node[0] in "?:" or node == "-" or _is_number(node):
        _fallback()
    return node


def _root(forms: list[_Node], kind: str) -> tuple[list[_Node], str]:
    if len(forms) != 1:
        _fallback()
    root = forms[0]
    if type(root) is not list or len(root) < 2 or root[0] != "define":
        _fallback()
    header = root[1]
    if type(header) is not list or len(header) != 2 or header[0] != kind:
        _fallback()
    name = header[1]
    if type(name) is not str:
        _fallback()
    return root, name


def _sections(
    root: list[_Node], known: Sequence[str], unsupported: dict[str, str], repeatable: str | None
) -> tuple[dict[str, list[_Node]], list[list[_Node]]]:
    single: dict[str, list[_Node]] = {}
    repeated: list[list[_Node]] = []
    for section in root[2:]:
        if type(section) is not list or not section:
            _fallback()
        head = section[0]
        if type(head) is not str or head in unsupported or head not in known:
            _fallback()
        if head == repeatable:
            repeated.append(section)
        elif head in single:
            _fallback()
        else:
            single[head] = section
    return single, repeated


def _requirements(node: list[_Node]) -> tuple[str, ...]:
    result: list[str] = []
    for item in node[1:]:
        if type(item) is not str or item not in _REQUIREMENT_FEATURES:
            _fallback()
        if item not in result:
            result.append(item)
    return tuple(result)


def _allowed_features(requirements: Sequence[str]) -> frozenset[str]:
    """The features usable without the checked reader's "used but not declared" warning."""
    enabled = {f for r in requirements for f in _REQUIREMENT_FEATURES.get(r, ())}
    # :action-costs brings functions with it, and numeric fluents allow total-cost.
    if ":action-costs" in enabled or ":numeric-fluents" in enabled:
        enabled |= {":action-costs", ":numeric-fluents"}
    return frozenset(enabled)


def _integer_costs(requirements: Sequence[str]) -> bool:
    enabled = {f for r in requirements for f in _REQUIREMENT_FEATURES.get(r, ())}
    return ":action-costs" in enabled and ":numeric-fluents" not in enabled


def _slot_fields(cls: type) -> tuple[str, ...]:
    """The fields of ``cls``, checked to be all there is to an instance.

    Building an instance by setting its slots is the same as calling ``cls``
    only for a frozen slotted dataclass without ``__post_init__`` whose slots
    are exactly its fields; anything else fails here, at import.
    """
    params = getattr(cls, "__dataclass_params__", None)
    names = tuple(f.name for f in fields(cls)) if params is not None else ()
    if (
        params is None
        or not params.frozen
        or hasattr(cls, "__post_init__")
        or set(getattr(cls, "__slots__", ())) != set(names)
    ):
        raise TypeError(f"{cls.__name__} cannot be built by setting its slots")
    return names


def _maker(cls: type) -> Callable[..., Any]:
    """A constructor for the frozen slotted dataclass ``cls`` taking every field.

    It builds the same object as ``cls(...)`` with all fields given, setting the
    slots directly instead of going through the generated ``__init__`` (whose
    ``object.__setattr__`` per field is most of the cost of a small object).
    """
    new = object.__new__
    setters = [getattr(cls, name).__set__ for name in _slot_fields(cls)]
    if len(setters) == 1:
        (set0,) = setters

        def make1(a: object) -> object:
            instance: object = new(cls)
            set0(instance, a)
            return instance

        return make1
    if len(setters) == 2:
        set0, set1 = setters

        def make2(a: object, b: object) -> object:
            instance: object = new(cls)
            set0(instance, a)
            set1(instance, b)
            return instance

        return make2
    set0, set1, set2 = setters

    def make3(a: object, b: object, c: object) -> object:
        instance: object = new(cls)
        set0(instance, a)
        set1(instance, b)
        set2(instance, c)
        return instance

    return make3


_new_typed_name: Callable[..., TypedName] = _maker(TypedName)
_new_number: Callable[..., Number] = _maker(Number)
_new_binary_op: Callable[..., BinaryOp] = _maker(BinaryOp)
_new_negate: Callable[..., Negate] = _maker(Negate)
_new_fluent_ref: Callable[..., FluentRef] = _maker(FluentRef)
_new_atom: Callable[..., Atom] = _maker(Atom)
_new_and: Callable[..., And] = _maker(And)
_new_not: Callable[..., Not] = _maker(Not)
_new_or: Callable[..., Or] = _maker(Or)
_new_imply: Callable[..., Imply] = _maker(Imply)
_new_exists: Callable[..., Exists] = _maker(Exists)
_new_forall: Callable[..., Forall] = _maker(Forall)
_new_equals: Callable[..., Equals] = _maker(Equals)
_new_comparison: Callable[..., Comparison] = _maker(Comparison)
_new_atom_effect: Callable[..., AtomEffect] = _maker(AtomEffect)
_new_numeric_effect: Callable[..., NumericEffect] = _maker(NumericEffect)
_new_conditional_effect: Callable[..., ConditionalEffect] = _maker(ConditionalEffect)
_new_forall_effect: Callable[..., ForallEffect] = _maker(ForallEffect)
_new_and_effect: Callable[..., AndEffect] = _maker(AndEffect)
_new_type_def: Callable[..., TypeDef] = _maker(TypeDef)
_new_predicate_def: Callable[..., PredicateDef] = _maker(PredicateDef)
_new_function_def: Callable[..., FunctionDef] = _maker(FunctionDef)


class _Builder:
    """Conditions, effects and expressions over the plain tree (shared by both kinds)."""

    __slots__ = (
        "allowed",
        "declared",
        "functions",
        "hierarchy",
        "integer_costs",
        "objects",
        "predicates",
        "used",
    )

    def __init__(self) -> None:
        self.hierarchy = TypeHierarchy(())
        # name -> parameters, only for names the checked reader would accept
        self.predicates: dict[str, tuple[TypedName, ...]] = {}
        self.functions: dict[str, tuple[TypedName, ...]] = {}
        self.objects: dict[str, tuple[str, ...]] = {}
        # features that may be used; None: any (problems never check them)
        self.allowed: frozenset[str] | None = None
        # with no :requirements at all, the features used (the checked reader names them)
        self.used: set[str] | None = None
        self.integer_costs = False
        # variable lists read so far (the hierarchy they were checked against is fixed)
        self.declared: dict[tuple[_Node, ...], tuple[TypedName, ...]] = {}

    def use(self, feature: str) -> None:
        allowed = self.allowed
        if allowed is None:
            if self.used is not None:
                self.used.add(feature)
        elif feature not in allowed:
            _fallback()

    # -- typed lists ---------------------------------------------------------

    def check_type(self, node: _Node) -> str:
        name = _name(node)
        if name[0] == "-" or name not in self.hierarchy:
            _fallback()
        self.use(":typing")
        return name

    def type_ref(self, node: _Node) -> tuple[str, ...]:
        if type(node) is list:
            if len(node) < 2 or node[0] != "either":
                _fallback()
            return tuple(dict.fromkeys([self.check_type(item) for item in node[1:]]))
        return (self.check_type(node),)

    def typed(self, items: Sequence[_Node], variables: bool) -> list[tuple[str, tuple[str, ...]]]:
        """``a b - t c`` -> [(a, (t,)), (b, (t,)), (c, (object,))]; names checked."""
        result: list[tuple[str, tuple[str, ...]]] = []
        pending: list[str] = []
        index = 0
        count = len(items)
        while index < count:
            item = items[index]
            if item == "-":
                if not pending or index + 1 >= count:
                    _fallback()
                types = self.type_ref(items[index + 1])
                result.extend([(name, types) for name in pending])
                pending = []
                index += 2
                continue
            if type(item) is not str or item[0] == "-":  # '-object' warns, '-1' is no name
                _fallback()
            if variables:
                if item[0] != "?" or len(item) == 1:
                    _fallback()
            else:
                _name(item)
            pending.append(item)
            index += 1
        result.extend([(name, _OBJECT_TYPES) for name in pending])
        return result

    def variables(self, node: _Node, scope: _Scope) -> tuple[tuple[TypedName, ...], _Scope]:
        if type(node) is not list:
            _fallback()
        # the same list (say '?q - component') comes again and again
        items = tuple(node)
        key: tuple[_Node, ...] | None = items
        try:
            known = self.declared.get(items)
        except TypeError:  # an '(either …)' in it: read it every time
            known = key = None
        if known is None:
            declared: list[TypedName] = []
            seen: set[str] = set()
            for name, types in self.typed(node, True):
                if name in seen:
                    _fallback()
                seen.add(name)
                declared.append(_new_typed_name(name, types))
            known = tuple(declared)
            if key is not None:
                self.declared[key] = known
        inner = dict(scope)
        for variable in known:
            inner[variable.name] = variable.types
        return known, inner

    # -- terms, atoms, expressions --------------------------------------------

    def arguments(
        self, node: list[_Node], parameters: tuple[TypedName, ...], scope: _Scope
    ) -> tuple[str, ...]:
        if len(node) != len(parameters) + 1:
            _fallback()
        args = tuple(node[1:])
        if all(map(scope.__contains__, args)):  # variables in scope (a list fails to hash)
            return args
        objects = self.objects
        compatible = self.hierarchy.compatible
        for index, parameter in enumerate(parameters, 1):
            arg = node[index]
            if type(arg) is not str:
                _fallback()
            if arg[0] == "?":
                if arg not in scope:
                    _fallback()
            else:
                types = objects.get(arg)
                if types is None or not compatible(types, parameter.types):
                    _fallback()
        return args

    def term(self, node: str, scope: _Scope) -> str:
        if not (node in scope if node[0] == "?" else node in self.objects):
            _fallback()
        return node

    def atom(self, node: _Node) -> tuple[str, tuple[TypedName, ...]]:
        """The predicate and its parameters of ``(p …)``."""
        if type(node) is not list or not node:
            _fallback()
        head = node[0]
        parameters = self.predicates.get(head) if type(head) is str else None
        if parameters is None:
            _fallback()
        return head, parameters

    def expression(self, node: _Node, scope: _Scope) -> Expression:
        if type(node) is str:
            if not _is_number(node):
                _fallback()  # a bare function (warns), a variable or a stray name
            value = float(node)
            if not math.isfinite(value):
                _fallback()
            return _new_number(value)
        if not node or type(node[0]) is not str:
            _fallback()
        head = node[0]
        if head in _ARITHMETIC:
            operands = [self.expression(item, scope) for item in node[1:]]
            self.use(":numeric-fluents")
            if len(operands) == 2:
                return _new_binary_op(head, operands[0], operands[1])
            if len(operands) == 1 and head == "-":
                return _new_negate(operands[0])
            _fallback()
        return self.fluent(node, scope)

    def fluent(self, node: _Node, scope: _Scope) -> FluentRef:
        if type(node) is not list or not node:
            _fallback()
        name = node[0]
        parameters = self.functions.get(name)  # (a list fails to hash)
        if parameters is None:
            _fallback()
        self.use(":action-costs" if name == TOTAL_COST else ":numeric-fluents")
        return _new_fluent_ref(name, self.arguments(node, parameters, scope))

    # -- conditions and effects ------------------------------------------------

    def condition(self, node: _Node, scope: _Scope) -> Condition:
        if type(node) is not list:
            _fallback()
        if not node:
            return TRUE
        head = node[0]
        parameters = self.predicates.get(head)  # never a connective (see _RESERVED)
        if parameters is not None:
            return _new_atom(head, self.arguments(node, parameters, scope))
        count = len(node) - 1
        if head == "and":
            parts: list[Condition] = []
            predicates = self.predicates
            for item in node[1:]:
                # an atom right here, else the recursion (a list head fails to hash)
                if type(item) is list and item and (found := predicates.get(item[0])) is not None:
                    parts.append(_new_atom(item[0], self.arguments(item, found, scope)))
                else:
                    parts.append(self.condition(item, scope))
            return _new_and(tuple(parts))
        if head == "not":
            if count != 1:
                _fallback()
            self.use(":negative-preconditions")
            return _new_not(self.condition(node[1], scope))
        if head in _COMPARISONS:
            if count != 2:
                _fallback()
            left, right = node[1], node[2]
            if head == "=" and self.is_term(left) and self.is_term(right):
                self.use(":equality")
                return _new_equals(self.term(left, scope), self.term(right, scope))
            self.use(":numeric-fluents")
            operator: Any = head  # one of _COMPARISONS
            return _new_comparison(
                operator, self.expression(left, scope), self.expression(right, scope)
            )
        if head == "or":
            self.use(":disjunctive-preconditions")
            return _new_or(tuple([self.condition(item, scope) for item in node[1:]]))
        if head == "imply":
            if count != 2:
                _fallback()
            self.use(":disjunctive-preconditions")
            return _new_imply(self.condition(node[1], scope), self.condition(node[2], scope))
        if head == "exists" or head == "forall":
            if count != 2:
                _fallback()
            self.use(
                ":existential-preconditions" if head == "exists" else ":universal-preconditions"
            )
            variables, inner = self.variables(node[1], scope)
            body = self.condition(node[2], inner)
            return (
                _new_exists(variables, body) if head == "exists" else _new_forall(variables, body)
            )
        _fallback()

    def is_term(self, node: _Node) -> bool:
        return type(node) is str and not _is_number(node) and node not in self.functions

    def effect(self, node: _Node, scope: _Scope) -> Effect:
        if type(node) is not list:
            _fallback()
        if not node:
            return AndEffect(())
        head = node[0]
        if type(head) is not str:
            _fallback()
        parameters = self.predicates.get(head)  # never a connective (see _RESERVED)
        if parameters is not None:
            return _new_atom_effect(_new_atom(head, self.arguments(node, parameters, scope)), True)
        count = len(node) - 1
        if head == "and":
            parts: list[Effect] = []
            predicates = self.predicates
            for item in node[1:]:
                if type(item) is list and item and (found := predicates.get(item[0])) is not None:
                    atom = _new_atom(item[0], self.arguments(item, found, scope))
                    parts.append(_new_atom_effect(atom, True))
                else:
                    parts.append(self.effect(item, scope))
            return _new_and_effect(tuple(parts))
        if head == "not":
            if count != 1:
                _fallback()
            inner = node[1]
            predicate, parameters = self.atom(inner)
            return _new_atom_effect(
                _new_atom(predicate, self.arguments(inner, parameters, scope)), False
            )
        if head in _ASSIGNS:
            if count != 2:
                _fallback()
            fluent = self.fluent(node[1], scope)  # a bare 0-ary function warns: not a list
            value = node[2]
            if (
                self.integer_costs
                and type(value) is str
                and _is_number(value)
                and not value.lstrip("+").isdigit()
            ):
                _fallback()
            return _new_numeric_effect(head, fluent, self.expression(value, scope))
        if head == "when":
            if count != 2:
                _fallback()
            self.use(":conditional-effects")
            return _new_conditional_effect(
                self.condition(node[1], scope), self.effect(node[2], scope)
            )
        if head == "forall":
            if count != 2:
                _fallback()
            self.use(":conditional-effects")
            variables, inner_scope = self.variables(node[1], scope)
            return _new_forall_effect(variables, self.effect(node[2], inner_scope))
        _fallback()


# ----------------------------------------------------------------------- domain


def _strip(text: str) -> str:
    """Lower-cased ``text`` without comments (each line keeps what precedes its ';').

    ``total-time`` anywhere (a warning in a metric, an error elsewhere) falls back.
    """
    if ";" in text:
        text = _COMMENT_RE.sub("", text)
    if TOTAL_TIME in text:
        _fallback()
    return text


def fast_domain(text: str, file: str | None) -> tuple[Domain, str | None]:
    """The domain in lower-cased ``text`` and the warning to give, or :class:`Fallback`.

    The one warning the fast path knows is the checked reader's for a domain with
    no ``:requirements`` that uses some feature: it is given at the ``(define``,
    which is always the first token (see :func:`hriplan.pddl.parser.parse_domain`).
    """
    stripped = _strip(text)
    if _GLUED_DASH_RE.search(stripped):
        _fallback()  # early: it warns
    declared = _REQUIREMENTS_RE.search(stripped)
    if (
        declared is not None
        and ":negative-preconditions" not in _allowed_features(declared[1].split())
        and _NEGATIVE_PRECONDITION_RE.search(stripped)
    ):
        _fallback()  # early: an undeclared requirement warns
    root, name = _root(_tree(stripped), "domain")
    single, action_nodes = _sections(root, _DOMAIN_SECTIONS, _UNSUPPORTED_SECTIONS, ":action")
    builder = _Builder()
    requirements: tuple[str, ...] = ()
    if ":requirements" in single:
        requirements = _requirements(single[":requirements"])
    if ":requirements" in single:
        builder.allowed = _allowed_features(requirements)
    else:
        builder.used = set()
    builder.integer_costs = _integer_costs(requirements)
    types = _types(builder, single.get(":types"))
    constants: list[TypedName] = []
    if ":constants" in single:
        for constant, constant_types in builder.typed(single[":constants"][1:], False):
            if constant in builder.objects:
                _fallback()
            builder.objects[constant] = constant_types
            constants.append(_new_typed_name(constant, constant_types))
    predicates = _declarations(builder, single.get(":predicates"), functions=False)
    functions = _declarations(builder, single.get(":functions"), functions=True)
    locations = _action_locations(stripped, file)
    if len(locations) != len(action_nodes):
        _fallback()
    actions: list[Action] = []
    seen: set[str] = set()
    for node, location in zip(action_nodes, locations, strict=True):
        action = _action(builder, node, location)
        if action.name in seen:
            _fallback()
        seen.add(action.name)
        actions.append(action)
    domain = Domain(
        name=name,
        requirements=requirements,
        types=types,
        constants=tuple(constants),
        predicates=tuple(predicates),  # type: ignore[arg-type]
        functions=tuple(functions),  # type: ignore[arg-type]
        actions=tuple(actions),
        source=file,
    )
    if builder.used:  # the checked reader's check_requirements, word for word
        return domain, "no :requirements section; assuming " + " ".join(sorted(builder.used))
    return domain, None


def _types(builder: _Builder, node: list[_Node] | None) -> tuple[TypeDef, ...]:
    if node is None:
        return ()
    builder.use(":typing")
    declared: dict[str, TypeDef] = {}
    parents_used: list[str] = []
    items = node[1:]
    pending: list[str] = []
    index = 0
    while index < len(items):
        item = items[index]
        if item == "-":
            if not pending or index + 1 >= len(items):
                _fallback()
            parent_node = items[index + 1]
            if type(parent_node) is list:
                if len(parent_node) < 2 or parent_node[0] != "either":
                    _fallback()
                parent_names = parent_node[1:]
            else:
                parent_names = [parent_node]
            for parent in parent_names:
                if _name(parent)[0] == "-":
                    _fallback()
            parents = tuple(dict.fromkeys(parent_names))
            parents_used.extend(parent_names)
            for type_name in pending:
                _declare_type(declared, type_name, parents)
            pending = []
            index += 2
            continue
        if _name(item)[0] == "-":
            _fallback()
        pending.append(item)
        index += 1
    for type_name in pending:
        _declare_type(declared, type_name, _OBJECT_TYPES)
    for parent in parents_used:
        if parent != OBJECT_TYPE and parent not in declared:
            _fallback()  # an undeclared parent warns
    builder.hierarchy = TypeHierarchy(declared.values())
    if builder.hierarchy.find_cycle() is not None:
        _fallback()
    return tuple(declared.values())


def _declare_type(declared: dict[str, TypeDef], name: str, parents: tuple[str, ...]) -> None:
    if name in parents or name == NUMBER_TYPE or name in declared:
        _fallback()
    if name == OBJECT_TYPE:
        if parents != _OBJECT_TYPES:
            _fallback()
        return
    declared[name] = _new_type_def(name, parents)


def _declarations(
    builder: _Builder, node: list[_Node] | None, functions: bool
) -> list[PredicateDef] | list[FunctionDef]:
    """The ``(:predicates …)`` or ``(:functions …)`` declarations, registered in ``builder``."""
    if node is None:
        return []
    if functions:
        builder.use(":numeric-fluents")
    result: list[Any] = []
    items = node[1:]
    index = 0
    while index < len(items):
        declaration = items[index]
        if type(declaration) is not list or not declaration:
            _fallback()
        name = _name(declaration[0])
        if name in builder.functions or name in builder.predicates or name in _RESERVED:
            _fallback()
        parameters, _ = builder.variables(declaration[1:], {})
        index += 1
        if not functions:
            builder.predicates[name] = parameters
            result.append(_new_predicate_def(name, parameters))
            continue
        if index < len(items) and items[index] == "-":
            if index + 1 >= len(items) or items[index + 1] != NUMBER_TYPE:
                _fallback()
            index += 2
        builder.functions[name] = parameters
        result.append(_new_function_def(name, parameters, NUMBER_TYPE))
    return result


def _action_locations(stripped: str, file: str | None) -> list[SourceLocation]:
    """Where each ``(:action`` starts, in order."""
    locations: list[SourceLocation] = []
    line = 1
    previous = 0
    for match in _ACTION_RE.finditer(stripped):
        keyword = match.start()
        offset = stripped.rfind("(", 0, keyword)
        between = stripped[offset + 1 : keyword]
        if offset < 0 or (between and not between.isspace()):
            continue  # not '(' ':action' (the caller then sees the counts differ)
        line += stripped.count("\n", previous, offset)
        previous = offset
        locations.append(SourceLocation(file, line, offset - stripped.rfind("\n", 0, offset)))
    return locations


def _action(builder: _Builder, node: list[_Node], location: SourceLocation) -> Action:
    if len(node) < 2:
        _fallback()
    name = _name(node[1])
    fields: dict[str, _Node] = {}
    items = node[2:]
    if len(items) % 2:
        _fallback()
    for index in range(0, len(items), 2):
        key = items[index]
        if type(key) is not str or key not in _ACTION_KEYS or key in fields:
            _fallback()
        fields[key] = items[index + 1]
    parameters: tuple[TypedName, ...] = ()
    scope: _Scope = {}
    if ":parameters" in fields:
        parameters, scope = builder.variables(fields[":parameters"], {})
    precondition = (
        builder.condition(fields[":precondition"], scope) if ":precondition" in fields else TRUE
    )
    effect = builder.effect(fields[":effect"], scope) if ":effect" in fields else AndEffect(())
    return Action(name, parameters, precondition, effect, location=location)


# ---------------------------------------------------------------------- problem


class _DomainFacts:
    """What problems of one domain look up again and again (kept across calls)."""

    __slots__ = (
        "constants",
        "constants_by_types",
        "domain",
        "functions",
        "hierarchy",
        "integer_costs",
        "predicates",
    )

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.hierarchy = TypeHierarchy(domain.types)
        self.predicates = {p.name: p.parameters for p in domain.predicates if _clean(p.name)}
        self.functions = {f.name: f.parameters for f in domain.functions if _clean(f.name)}
        self.constants = {c.name: c.types for c in domain.constants}
        self.constants_by_types: dict[tuple[str, ...], list[str]] = {}
        for constant in domain.constants:
            self.constants_by_types.setdefault(constant.types, []).append(constant.name)
        self.integer_costs = _integer_costs(domain.requirements)


def _clean(name: str) -> bool:
    """A name the checked reader accepts as a predicate or function name."""
    return (
        bool(name)
        and name[0] not in "?:"
        and not _is_number(name)
        and name not in _RESERVED
        and name != TOTAL_TIME
    )


_FACTS: OrderedDict[int, _DomainFacts] = OrderedDict()
_FACTS_KEPT = 8
_FACTS_LOCK = threading.Lock()


def _facts(domain: Domain) -> _DomainFacts:
    with _FACTS_LOCK:
        facts = _FACTS.get(id(domain))
        if facts is not None and facts.domain is domain:
            _FACTS.move_to_end(id(domain))
            return facts
    facts = _DomainFacts(domain)
    with _FACTS_LOCK:
        _FACTS[id(domain)] = facts
        while len(_FACTS) > _FACTS_KEPT:
            _FACTS.popitem(last=False)
    return facts


def fast_problem(text: str, domain: Domain, file: str | None) -> Problem:
    """The problem in lower-cased ``text`` for ``domain``, or :class:`Fallback`."""
    stripped = _strip(text)
    split = _split_init(stripped)
    root, name = _root(_tree(stripped if split is None else split[0]), "problem")
    single, _ = _sections(root, _PROBLEM_SECTIONS, _PROBLEM_UNSUPPORTED, None)
    facts = _facts(domain)
    builder = _Builder()
    builder.hierarchy = facts.hierarchy
    builder.predicates = facts.predicates
    builder.functions = facts.functions
    builder.integer_costs = facts.integer_costs
    builder.objects = dict(facts.constants)
    domain_node = single.get(":domain")
    if domain_node is None or len(domain_node) != 2 or _name(domain_node[1]) != domain.name:
        _fallback()
    requirements: tuple[str, ...] = ()
    if ":requirements" in single:
        requirements = _requirements(single[":requirements"])
    by_types = {types: list(names) for types, names in facts.constants_by_types.items()}
    declared: list[TypedName] = []
    if ":objects" in single:
        declared = _objects(builder, single[":objects"][1:], by_types)
    init_node = single.get(":init")
    if split is not None:
        if init_node != [":init"]:
            _fallback()  # the '(:init' found was not the section
        atoms, numeric = _init(builder, split[1], by_types)
    elif init_node is not None:
        atoms, numeric = _init(builder, _tree_columns(init_node), by_types)
    else:
        atoms, numeric = (), ()
    goal_node = single.get(":goal")
    if goal_node is None or len(goal_node) != 2:
        _fallback()
    goal = builder.condition(goal_node[1], {})
    metric = None
    if ":metric" in single:
        metric_node = single[":metric"]
        if len(metric_node) != 3 or metric_node[1] not in ("minimize", "maximize"):
            _fallback()
        metric = Metric(metric_node[1], builder.expression(metric_node[2], {}))
    return Problem(
        name=name,
        domain_name=domain.name,
        requirements=requirements,
        objects=tuple(declared),
        init_atoms=atoms,
        init_numeric=numeric,
        goal=goal,
        metric=metric,
        source=file,
    )


_Columns: TypeAlias = tuple[list[tuple[str, ...]], list[tuple[str, ...]], list[str]]


def _tree_columns(node: list[_Node]) -> _Columns:
    """The facts of an ``(:init …)`` list: atoms, then fluents and their value texts."""
    items = node[1:]
    if not _all_lists(items):
        _fallback()
    numeric_mask = list(map(eq, map(_FIRST, items), repeat("=")))  # () fails here
    keys = list(map(tuple, compress(items, map(not_, numeric_mask))))
    assignments = list(compress(items, numeric_mask))
    if set(map(len, assignments)) - {3}:
        _fallback()
    targets = list(map(_SECOND, assignments))
    texts = list(map(_THIRD, assignments))
    if not _all_lists(targets) or not _all_strs(texts):
        _fallback()
    return keys, list(map(tuple, targets)), texts


def _split_init(stripped: str) -> tuple[str, _Columns] | None:
    """The text with the facts of its ``(:init …)`` cut out, and those facts.

    Only for the common layout of one fact per line, ``(p a b)`` or ``(= (f a) 5)``,
    with the closing ``)`` of the section first on its line; None otherwise (the
    tree then has the facts). One regex reads all the lines.
    """
    start = stripped.find("(:init")
    after = start + len("(:init")
    if start < 0 or stripped[after : after + 1] not in (" ", "\t", "\r", "\n"):
        return None
    end = _INIT_END_RE.search(stripped, after)
    if end is None:
        return None
    # (a slice: '^' would not match at a start position given to findall)
    lines = _FACT_LINE_RE.findall(stripped[after : end.start()])
    if any(map(_JUNK, lines)):
        return None
    atoms = list(filter(None, map(_ATOM, lines)))
    fluents = list(filter(None, map(_FLUENT, lines)))
    texts = list(filter(None, map(_VALUE, lines)))
    if len(atoms) + len(fluents) != len(lines) or len(texts) != len(fluents):
        return None  # an empty (p) or (= () 5): the tree decides
    rest = stripped[:start] + "(:init)" + stripped[end.end() :]
    keys = list(map(tuple, map(str.split, atoms)))
    return rest, (keys, list(map(tuple, map(str.split, fluents))), texts)


# The lines of a one-fact-per-line :init up to the line that starts with ')'.
_INIT_END_RE = re.compile(r"\n[ \t]*\)")
_FACT_LINE_RE = re.compile(
    r"^\s*(?:"
    r"\(=[ \t]*\(([^()\n]*)\)[ \t]*([^\s()]+)[ \t]*\)"  # (= (f a) 5): fluent, value
    r"|\([ \t]*([^()=\s][^()\n]*)\)"  # (p a b): atom
    r"|(\S.*)"  # anything else
    r")[ \t\r]*$",
    re.MULTILINE,
)
_FLUENT = itemgetter(0)
_VALUE = itemgetter(1)
_ATOM = itemgetter(2)
_JUNK = itemgetter(3)


def _objects(
    builder: _Builder, items: list[_Node], by_types: dict[tuple[str, ...], list[str]]
) -> list[TypedName]:
    """``a b - t c …`` of ``(:objects …)``, added to ``builder.objects`` and ``by_types``."""
    names: list[str] = []
    types_column: list[tuple[str, ...]] = []
    start = 0
    count = len(items)
    while start < count:
        try:
            dash = items.index("-", start)
        except ValueError:
            dash = count
        group = items[start:dash]
        types: tuple[str, ...] = _OBJECT_TYPES
        if dash < count:
            if not group or dash + 1 >= count:
                _fallback()
            types = builder.type_ref(items[dash + 1])
        names += group
        types_column += repeat(types, len(group))
        by_types.setdefault(types, []).extend(group)
        start = dash + 2
    if not _all_strs(names) or any(map(str.startswith, names, repeat(("?", ":", "-")))):
        _fallback()  # a list, a variable, a keyword, '-object' (warns) or '-1'
    firsts = set(map(_FIRST, names))
    if (firsts & _SIGNS or any(map(str.isdecimal, firsts))) and any(map(_is_number, names)):
        _fallback()
    objects = builder.objects
    if len(set(names)) != len(names) or not objects.keys().isdisjoint(names):
        _fallback()  # declared twice, or a constant again
    objects.update(zip(names, types_column, strict=True))
    return _make(TypedName, names, types_column)


def _init(
    builder: _Builder, columns: _Columns, by_types: dict[tuple[str, ...], list[str]]
) -> tuple[tuple[Atom, ...], tuple[NumericInit, ...]]:
    """The initial facts, checked column by column (the loops run in C)."""
    keys, fluent_keys, texts = columns
    slots = _Slots(by_types, builder.hierarchy)
    # atoms: (p a b) with p a predicate and a, b objects that fit its slots
    if len(set(keys)) != len(keys):
        _fallback()  # a fact listed twice warns (a nested list fails the hashing)
    _check_columns(keys, slots, builder.predicates)
    atoms = _make(Atom, list(map(_FIRST, keys)), list(map(_REST, keys)))
    # numeric: (= (f a b) 5) with a plain number (an integer under :action-costs)
    # (isdecimal and the regex's \d are both Unicode category Nd)
    if not all(map(str.isdecimal, texts)) and not all(map(_NUMBER_RE.fullmatch, texts)):
        _fallback()
    if builder.integer_costs and not all(map(str.isdigit, texts)):
        _fallback()
    values = list(map(float, texts))
    if not all(map(math.isfinite, values)):
        _fallback()
    if len(set(fluent_keys)) != len(fluent_keys):
        _fallback()  # two values (an error) or the same one twice (a warning)
    _check_columns(fluent_keys, slots, builder.functions)
    fluents = _make(FluentRef, list(map(_FIRST, fluent_keys)), list(map(_REST, fluent_keys)))
    return tuple(atoms), tuple(_make(NumericInit, fluents, values))


_FIRST = itemgetter(0)
_SECOND = itemgetter(1)
_THIRD = itemgetter(2)
_REST = itemgetter(slice(1, None))
_INNER = itemgetter(slice(1, -1))
_AFTER_EQUALS = itemgetter(slice(2, -1))


def _all_lists(nodes: list[_Node]) -> bool:
    return not nodes or set(map(type, nodes)) == {list}


def _all_strs(nodes: list[_Node]) -> bool:
    return not nodes or set(map(type, nodes)) == {str}


class _Slots:
    """Per parameter type list, the objects that may fill a slot of that type."""

    __slots__ = ("by_types", "compatible", "fits")

    def __init__(
        self, by_types: dict[tuple[str, ...], list[str]], hierarchy: TypeHierarchy
    ) -> None:
        self.by_types = by_types
        self.compatible = hierarchy.compatible
        self.fits: dict[tuple[str, ...], frozenset[str]] = {}

    def members(self, allowed: tuple[str, ...]) -> frozenset[str]:
        members = self.fits.get(allowed)
        if members is None:
            groups = [
                names for types, names in self.by_types.items() if self.compatible(types, allowed)
            ]
            members = self.fits[allowed] = frozenset().union(*groups)
        return members


def _check_columns(
    keys: list[tuple[str, ...]], slots: _Slots, declared: dict[str, tuple[TypedName, ...]]
) -> None:
    """Every ``(name arg …)`` names a declared symbol, with its arity and fitting objects."""
    names = list(map(_FIRST, keys))
    by_name: dict[str, list[tuple[str, ...]]] = {name: [] for name in set(names)}
    if not declared.keys() >= by_name.keys():
        _fallback()  # an undeclared name
    # by_name[key[0]].append(key) for every key, in C
    deque(map(list.append, map(by_name.__getitem__, names), keys), maxlen=0)
    for name, group in by_name.items():
        parameters = declared[name]
        if set(map(len, group)) != {len(parameters) + 1}:
            _fallback()
        for index, parameter in enumerate(parameters, 1):
            if not slots.members(parameter.types).issuperset(map(itemgetter(index), group)):
                _fallback()


def _make(cls: type[_M], *columns: list[Any]) -> list[_M]:
    """Instances of the frozen slotted dataclass ``cls``, one per row of ``columns``.

    The same objects as ``cls(*row)`` (all fields set, nothing else), built by
    setting the slots directly: the generated ``__init__`` costs a Python call
    per object, which is most of the time for large ``:init`` sections.
    """
    count = len(columns[0])
    instances = list(map(object.__new__, repeat(cls, count)))
    for name, column in zip(_FIELDS[cls], columns, strict=True):
        deque(map(getattr(cls, name).__set__, instances, column), maxlen=0)
    return instances


_FIELDS: dict[type, tuple[str, ...]] = {
    cls: _slot_fields(cls) for cls in (Atom, FluentRef, NumericInit, TypedName)
}
