"""Our validator against unified-planning's, on seeded random walks through catalogue problems.

The goal of each problem is replaced by a description of the final state our
simulator computed (its atoms, some atoms it says are false, each fluent's value
within 1e-6), so UP accepts the plan only if it computes the same states.
Inserting a step our simulator finds inapplicable must make both reject the plan.
"""

from __future__ import annotations

import itertools
import random
import warnings
from pathlib import Path

import pytest

from hriplan.errors import UnsupportedFeatureError
from hriplan.pddl import PddlWarning, load_domain, load_problem
from hriplan.pddl.model import (
    And,
    Atom,
    Comparison,
    Condition,
    Domain,
    Not,
    Number,
    Problem,
)
from hriplan.pddl.typing_index import objects_of_types
from hriplan.planner.api import PlanStep
from hriplan.planner.validate import PlanSimulator, State, StepFailure, validate_plan

pytest.importorskip("unified_planning")
from hriplan.planner.backends.unified import validate_with_unified_planning

CATALOGUE = Path(__file__).resolve().parents[1] / "catalogue"
MAX_GROUND_STEPS = 400


def _problems() -> list[Path]:
    return (
        sorted(p for p in CATALOGUE.glob("*/*.pddl") if p.name != "domain.pddl")
        if CATALOGUE.is_dir()
        else []
    )


def _ground_steps(simulator: PlanSimulator) -> list[PlanStep]:
    steps: list[PlanStep] = []
    for action in simulator.domain.actions:
        domains = [objects_of_types(simulator.by_type, p.types) for p in action.parameters]
        for args in itertools.product(*domains):
            steps.append(PlanStep(action.name, args))
            if len(steps) > MAX_GROUND_STEPS:
                return steps
    return steps


def _describe(state: State, seen_atoms: set[Atom]) -> Condition:
    parts: list[Condition] = sorted(state.atoms, key=str)
    parts.extend(Not(atom) for atom in sorted(seen_atoms - state.atoms, key=str))
    for fluent, value in sorted(state.fluents.items(), key=str):
        parts.append(Comparison(">=", fluent, Number(value - 1e-6)))
        parts.append(Comparison("<=", fluent, Number(value + 1e-6)))
    return And(tuple(parts))


def _with_goal(problem: Problem, goal: Condition) -> Problem:
    return Problem(
        problem.name,
        problem.domain_name,
        problem.requirements,
        problem.objects,
        problem.init_atoms,
        problem.init_numeric,
        goal,
        None,
    )


def _walk(
    simulator: PlanSimulator, steps: list[PlanStep], rng: random.Random, length: int
) -> tuple[list[PlanStep], State, set[Atom], PlanStep | None]:
    """A random executable plan, its final state, every atom seen, and a step that fails."""
    state = simulator.initial_state()
    seen = set(state.atoms)
    plan: list[PlanStep] = []
    failing: PlanStep | None = None
    for _ in range(length):
        order = steps[:]
        rng.shuffle(order)
        chosen = None
        for step in order:
            outcome = simulator.apply(state, step)
            if isinstance(outcome, StepFailure):
                failing = failing or step
                continue
            chosen, state = step, outcome
            break
        if chosen is None:
            break
        plan.append(chosen)
        seen |= state.atoms
    return plan, state, seen, failing


def _load(path: Path) -> tuple[Domain, Problem]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PddlWarning)
        domain = load_domain(path.parent / "domain.pddl")
        return domain, load_problem(path, domain)


@pytest.mark.parametrize("path", _problems(), ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_random_walks_agree_with_unified_planning(path: Path) -> None:
    domain, problem = _load(path)
    simulator = PlanSimulator(domain, problem)
    steps = _ground_steps(simulator)
    if len(steps) > MAX_GROUND_STEPS:
        pytest.skip("too many ground steps for a random walk")
    try:
        validate_with_unified_planning(domain, problem, ())
    except UnsupportedFeatureError as error:
        pytest.skip(f"unified-planning cannot express this problem: {error.message}")
    rng = random.Random(f"{path.parent.name}/{path.name}")
    for _ in range(2):
        plan, final, seen, failing = _walk(simulator, steps, rng, rng.randint(3, 12))
        described = _with_goal(problem, _describe(final, seen))
        ours = validate_plan(domain, described, plan)
        assert ours.valid, ours
        assert validate_with_unified_planning(domain, described, tuple(plan)), (plan, final)
        if failing is not None and plan:
            cut = rng.randrange(len(plan))
            state = simulator.initial_state()
            for step in plan[:cut]:
                outcome = simulator.apply(state, step)
                assert not isinstance(outcome, StepFailure)
                state = outcome
            if isinstance(simulator.apply(state, failing), StepFailure):
                broken = (*plan[:cut], failing, *plan[cut:])
                assert not validate_plan(domain, described, broken).valid
                assert not validate_with_unified_planning(domain, described, broken), broken
