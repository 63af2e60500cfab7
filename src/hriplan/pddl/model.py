"""The lifted PDDL 2.1 model: immutable, hashable, shared by every later phase.

Terms are plain strings: a variable starts with ``?``, anything else is an
object or constant name. All names are lower-cased by the parser (PDDL is case
insensitive). Sequences are tuples, in source order, so that
``parse(write(model)) == model``. Source positions are kept out of equality.

Conditions: Atom, Equals, Not, And, Or, Imply, Exists, Forall, Comparison.
Numeric expressions: Number, FluentRef, BinaryOp, Negate.
Effects: AtomEffect, NumericEffect, ConditionalEffect, ForallEffect, AndEffect.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, TypeAlias

OBJECT_TYPE = "object"
NUMBER_TYPE = "number"


@dataclass(frozen=True, slots=True)
class SourceLocation:
    """Where a construct starts in its file (1-based line and column)."""

    file: str | None
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file or '<string>'}:{self.line}:{self.column}"


def is_variable(term: str) -> bool:
    """True for a ``?variable`` term."""
    return term.startswith("?")


@dataclass(frozen=True, slots=True)
class TypedName:
    """A name (parameter, object, constant) and its type; several types mean ``(either …)``."""

    name: str
    types: tuple[str, ...] = (OBJECT_TYPE,)


@dataclass(frozen=True, slots=True)
class TypeDef:
    """A declared type and its supertypes (more than one only with ``(either …)``)."""

    name: str
    parents: tuple[str, ...] = (OBJECT_TYPE,)


@dataclass(frozen=True, slots=True)
class PredicateDef:
    name: str
    parameters: tuple[TypedName, ...]


@dataclass(frozen=True, slots=True)
class FunctionDef:
    """A function (fluent) declaration; ``result_type`` is ``number`` in PDDL 2.1."""

    name: str
    parameters: tuple[TypedName, ...]
    result_type: str = NUMBER_TYPE


# ----------------------------------------------------------------- expressions


@dataclass(frozen=True, slots=True)
class Number:
    value: float


@dataclass(frozen=True, slots=True)
class FluentRef:
    """``(function arg …)`` used as a numeric value (``total-time`` included)."""

    function: str
    args: tuple[str, ...] = ()


ArithmeticOperator: TypeAlias = Literal["+", "-", "*", "/"]


@dataclass(frozen=True, slots=True)
class BinaryOp:
    op: ArithmeticOperator
    left: Expression
    right: Expression


@dataclass(frozen=True, slots=True)
class Negate:
    """Unary minus: ``(- e)``."""

    operand: Expression


Expression: TypeAlias = Number | FluentRef | BinaryOp | Negate

# ------------------------------------------------------------------ conditions


@dataclass(frozen=True, slots=True)
class Atom:
    predicate: str
    args: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Equals:
    """Term equality ``(= ?a ?b)`` (requirement ``:equality``), not numeric ``=``."""

    left: str
    right: str


@dataclass(frozen=True, slots=True)
class Not:
    operand: Condition


@dataclass(frozen=True, slots=True)
class And:
    parts: tuple[Condition, ...] = ()


@dataclass(frozen=True, slots=True)
class Or:
    parts: tuple[Condition, ...] = ()


@dataclass(frozen=True, slots=True)
class Imply:
    antecedent: Condition
    consequent: Condition


@dataclass(frozen=True, slots=True)
class Exists:
    variables: tuple[TypedName, ...]
    body: Condition


@dataclass(frozen=True, slots=True)
class Forall:
    variables: tuple[TypedName, ...]
    body: Condition


ComparisonOperator: TypeAlias = Literal["<", "<=", "=", ">=", ">"]


@dataclass(frozen=True, slots=True)
class Comparison:
    """Numeric comparison ``(op left right)``."""

    op: ComparisonOperator
    left: Expression
    right: Expression


Condition: TypeAlias = Atom | Equals | Not | And | Or | Imply | Exists | Forall | Comparison

TRUE: Condition = And(())

# --------------------------------------------------------------------- effects


@dataclass(frozen=True, slots=True)
class AtomEffect:
    """Add (``positive``) or delete an atom."""

    atom: Atom
    positive: bool = True


AssignOperator: TypeAlias = Literal["assign", "increase", "decrease", "scale-up", "scale-down"]


@dataclass(frozen=True, slots=True)
class NumericEffect:
    op: AssignOperator
    fluent: FluentRef
    value: Expression


@dataclass(frozen=True, slots=True)
class ConditionalEffect:
    """``(when condition effect)``."""

    condition: Condition
    effect: Effect


@dataclass(frozen=True, slots=True)
class ForallEffect:
    variables: tuple[TypedName, ...]
    effect: Effect


@dataclass(frozen=True, slots=True)
class AndEffect:
    parts: tuple[Effect, ...] = ()


Effect: TypeAlias = AtomEffect | NumericEffect | ConditionalEffect | ForallEffect | AndEffect

# ------------------------------------------------------------ domain, problem


@dataclass(frozen=True, slots=True)
class Action:
    name: str
    parameters: tuple[TypedName, ...]
    precondition: Condition
    effect: Effect
    location: SourceLocation | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class Domain:
    name: str
    requirements: tuple[str, ...]
    types: tuple[TypeDef, ...]
    constants: tuple[TypedName, ...]
    predicates: tuple[PredicateDef, ...]
    functions: tuple[FunctionDef, ...]
    actions: tuple[Action, ...]
    source: str | None = field(default=None, compare=False, repr=False)

    def action(self, name: str) -> Action:
        """The action called ``name`` (case-insensitive); KeyError if absent."""
        lowered = name.lower()
        for action in self.actions:
            if action.name == lowered:
                return action
        raise KeyError(name)


@dataclass(frozen=True, slots=True)
class NumericInit:
    """``(= (f args) value)`` in a problem's ``:init``."""

    fluent: FluentRef
    value: float


MetricDirection: TypeAlias = Literal["minimize", "maximize"]


@dataclass(frozen=True, slots=True)
class Metric:
    direction: MetricDirection
    expression: Expression


@dataclass(frozen=True, slots=True)
class Problem:
    name: str
    domain_name: str
    requirements: tuple[str, ...]
    objects: tuple[TypedName, ...]
    init_atoms: tuple[Atom, ...]
    init_numeric: tuple[NumericInit, ...]
    goal: Condition
    metric: Metric | None = None
    source: str | None = field(default=None, compare=False, repr=False)
