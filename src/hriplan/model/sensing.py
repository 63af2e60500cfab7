"""From percepts to the sensed state, and from a state to the problem to replan from.

The monitor's rule (paper, section 3.1): the state after an action is its effects applied to
the old state, then the external facts overwritten by what the robot sensed. Internal and
definition facts are never touched here.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import replace

from hriplan.model.attributes import EXTERNAL_PREDICATES, PERCEPT_FACTS, PerceptKind
from hriplan.model.judge import Judgement
from hriplan.pddl.model import Atom, FluentRef, NumericInit, Problem


def sensed_atoms(
    atoms: Iterable[Atom],
    percept: PerceptKind,
    *,
    component: str,
    event: str | None = None,
    judgement: Judgement | None = None,
) -> frozenset[Atom]:
    """``atoms`` with the external facts ``percept`` sets overwritten.

    ``component`` is the current component's PDDL object, ``event`` the detected event's
    (for ``PerceptKind.EVENT``), ``judgement`` the answer's (for ``PerceptKind.ANSWER``).
    """
    result = set(atoms)
    for update in PERCEPT_FACTS[percept]:
        assert update.symbol in EXTERNAL_PREDICATES, update.symbol
        args = []
        for placeholder in update.args:
            if placeholder == "component":
                args.append(component)
            elif placeholder == "event":
                if event is None:
                    raise ValueError(f"percept {percept.value} needs the detected event")
                args.append(event)
            else:
                raise ValueError(f"unknown placeholder {placeholder!r}")
        atom = Atom(update.symbol, tuple(args))
        value = update.value
        if value == "plausible":
            value = judgement is not None and judgement.plausible
        elif value == "correct":
            value = judgement is not None and judgement.correct
        if value:
            result.add(atom)
        else:
            result.discard(atom)
    return frozenset(result)


def problem_from_state(
    problem: Problem, atoms: Iterable[Atom], fluents: Mapping[FluentRef, float]
) -> Problem:
    """The same problem (objects, goal) with ``atoms``/``fluents`` as its initial state."""
    init_atoms = tuple(sorted(set(atoms), key=lambda a: (a.predicate, a.args)))
    init_numeric = tuple(
        NumericInit(fluent, float(value))
        for fluent, value in sorted(
            fluents.items(), key=lambda item: (item[0].function, item[0].args)
        )
    )
    return replace(problem, init_atoms=init_atoms, init_numeric=init_numeric)
