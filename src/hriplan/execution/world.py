"""The executor's view of the world: the grounded task, and the three kinds of facts.

The paper's conceptual model has three kinds of attributes, and the executor
keeps them apart:

* **definition** facts are static: grounding folded them into the actions;
  nothing at run time may change them;
* **internal** facts change only by applying an action's effects
  (``World.apply``);
* **external** facts are overwritten from what the robot senses
  (``World.overwrite``); only atoms of the task's external predicates may be
  overwritten — anything else is a programming error and raises.

The state after a step is therefore ``overwrite(apply(state, step), sensed)``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from hriplan.errors import ExecutionError
from hriplan.pddl.model import Atom, Domain, FluentRef, Problem
from hriplan.pddl.typing_index import TypeHierarchy, objects_by_type, problem_objects
from hriplan.planner.api import Plan, PlanStep
from hriplan.planner.task import GroundAction, GroundTask, State


@dataclass(frozen=True, slots=True)
class Sensed:
    """External facts as sensed after a step: atoms to set true / false, fluent values."""

    true: frozenset[Atom] = frozenset()
    false: frozenset[Atom] = frozenset()
    values: Mapping[FluentRef, float] | None = None

    @property
    def empty(self) -> bool:
        return not self.true and not self.false and not self.values

    def merged(self, other: Sensed) -> Sensed:
        """``other`` wins where both speak about the same atom or fluent."""
        true = (self.true - other.false) | other.true
        false = (self.false - other.true) | other.false
        values = dict(self.values or {})
        values.update(other.values or {})
        return Sensed(frozenset(true), frozenset(false), values or None)


def external_atoms(
    domain: Domain, problem: Problem, external_predicates: Iterable[str]
) -> frozenset[Atom]:
    """Every type-correct ground atom of the external predicates (what a percept may set)."""
    wanted = set(external_predicates)
    hierarchy = TypeHierarchy(domain.types)
    by_type = objects_by_type(hierarchy, problem_objects(domain, problem))
    atoms: set[Atom] = set()
    for predicate in domain.predicates:
        if predicate.name not in wanted:
            continue
        combos: list[tuple[str, ...]] = [()]
        for parameter in predicate.parameters:
            choices: list[str] = []
            for type_name in parameter.types:
                choices.extend(by_type.get(type_name, ()))
            combos = [(*prefix, obj) for prefix in combos for obj in dict.fromkeys(choices)]
        atoms.update(Atom(predicate.name, args) for args in combos)
    return frozenset(atoms)


class World:
    """A grounded task plus the executor's operations on its states."""

    def __init__(
        self,
        task: GroundTask,
        *,
        external_predicates: Iterable[str],
        external_functions: Iterable[str] = (),
    ) -> None:
        self.task = task
        self.external_predicates = frozenset(external_predicates)
        self.external_functions = frozenset(external_functions)
        self._by_step: dict[PlanStep, GroundAction] = {a.step: a for a in task.actions}
        self._fact_ids = task.fact_ids
        self._var_ids = task.variable_ids

    @property
    def initial_state(self) -> State:
        return self.task.init

    def action(self, step: PlanStep) -> GroundAction | None:
        """The ground action of ``step``, or None when grounding never reached it."""
        return self._by_step.get(step)

    def applicable(self, state: State, step: PlanStep) -> bool:
        action = self._by_step.get(step)
        return action is not None and action.applicable(state)

    def apply(self, state: State, step: PlanStep) -> State:
        """The internal transition: ``step``'s effects applied to ``state``."""
        action = self._by_step.get(step)
        if action is None:
            raise ExecutionError(f"plan step {step} is not an action of the grounded task")
        return action.apply(state)

    def is_goal(self, state: State) -> bool:
        return self.task.is_goal(state)

    def holds(self, state: State, atom: Atom) -> bool:
        """True when ``atom`` is true in ``state`` (static atoms included)."""
        index = self._fact_ids.get(atom)
        if index is not None:
            return bool(state.facts >> index & 1)
        return atom in self.task.static_atoms

    def value(self, state: State, fluent: FluentRef) -> float | None:
        """The value of a numeric fluent in ``state`` (None when folded away or unknown)."""
        index = self._var_ids.get(fluent)
        return None if index is None else state.values[index]

    def overwrite(self, state: State, sensed: Sensed) -> State:
        """The external transition: external atoms and fluents replaced by ``sensed``.

        Atoms grounding found irrelevant (no condition reads them) are skipped;
        an atom of a non-external predicate raises ``ExecutionError``.
        """
        if sensed.empty:
            return state
        facts = state.facts
        for atom, value in [(a, True) for a in sensed.true] + [(a, False) for a in sensed.false]:
            if atom.predicate not in self.external_predicates:
                raise ExecutionError(
                    f"percepts may only change external facts; ({atom.predicate} …) is not one",
                    hint="mark the predicate external in the model, or change it by an action",
                )
            index = self._fact_ids.get(atom)
            if index is None:
                continue  # irrelevant for every condition: nothing to overwrite
            facts = facts | (1 << index) if value else facts & ~(1 << index)
        values = state.values
        if sensed.values:
            changed = list(values)
            for fluent, number in sensed.values.items():
                if fluent.function not in self.external_functions:
                    raise ExecutionError(
                        f"percepts may only change external fluents; {fluent.function} is not one"
                    )
                index = self._var_ids.get(fluent)
                if index is not None:
                    changed[index] = number
            values = tuple(changed)
        return State(facts, values)

    def differences(self, expected: State, sensed: State) -> list[str]:
        """The external atoms whose truth differs between two states, as text."""
        diff = expected.facts ^ sensed.facts
        out: list[str] = []
        facts = self.task.facts
        while diff:
            low = diff & -diff
            index = low.bit_length() - 1
            atom = facts[index]
            sign = "" if sensed.facts >> index & 1 else "not "
            out.append(f"{sign}({' '.join((atom.predicate, *atom.args))})")
            diff ^= low
        if expected.values != sensed.values:
            for index, (a, b) in enumerate(zip(expected.values, sensed.values, strict=True)):
                if a != b:
                    fluent = self.task.variables[index]
                    out.append(f"({' '.join((fluent.function, *fluent.args))}) = {b:g}")
        return out

    def check_plan(self, state: State, plan: Plan) -> str | None:
        """None when ``plan`` is executable from ``state`` and reaches the goal, else why not."""
        current = state
        for position, step in enumerate(plan):
            action = self._by_step.get(step)
            if action is None:
                return f"step {position} {step} is not an action of the grounded task"
            if not action.applicable(current):
                return f"step {position} {step} is not applicable"
            current = action.apply(current)
        if not self.task.is_goal(current):
            return "the plan does not reach the goal"
        return None

    def true_atoms(self, state: State) -> list[Atom]:
        return self.task.true_atoms(state)
