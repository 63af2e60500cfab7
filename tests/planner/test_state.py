"""States: the incrementally kept hash, in-place application and forced chains."""

from __future__ import annotations

import itertools
import math
import random

import pytest
from conftest import REPO_ROOT, load_pair
from random_tasks import random_task

from hriplan.pddl.parser import parse_domain, parse_problem
from hriplan.planner.grounding import ground
from hriplan.planner.task import GroundTask, State, values_hash


def _walk(task: GroundTask, seed: int, steps: int = 40) -> list[State]:
    rng = random.Random(seed)
    state = task.init
    states = [state]
    for _ in range(steps):
        applicable = task.applicable(state)
        if not applicable:
            break
        state = task.actions[rng.choice(applicable)].apply(state)
        states.append(state)
    return states


def _random_ground(seed: int) -> GroundTask:
    domain_text, problem_text = random_task(seed)
    domain = parse_domain(domain_text)
    return ground(domain, parse_problem(problem_text, domain))


@pytest.mark.parametrize("seed", range(40))
def test_incremental_values_hash_equals_a_fresh_one(seed: int) -> None:
    for state in _walk(_random_ground(seed), seed):
        fresh = State(state.facts, state.values)
        assert state.values_hash == values_hash(state.values)
        assert fresh == state and hash(fresh) == hash(state)


@pytest.mark.parametrize("seed", range(40))
def test_apply_in_place_matches_apply(seed: int) -> None:
    task = _random_ground(seed)
    rng = random.Random(seed)
    state = task.init
    values = list(state.values)
    facts, running = state.facts, state.values_hash
    for _ in range(40):
        applicable = task.applicable(state)
        if not applicable:
            break
        action = task.actions[rng.choice(applicable)]
        state = action.apply(state)
        facts, running = action.apply_in_place(facts, values, running)
        assert facts == state.facts
        assert tuple(values) == state.values
        assert running == state.values_hash


def test_states_differing_in_one_value_differ_and_nan_is_kept_apart() -> None:
    a = State(1, (0.0, 1.0, 2.0))
    b = State(1, (0.0, 1.0, 3.0))
    assert a != b and len({a, b}) == 2
    assert State(1, (0.0, -0.0)) == State(1, (-0.0, 0.0))
    assert len({State(1, (0.0, 1.0, 2.0)), a}) == 1
    nan = math.nan
    assert State(0, (nan,)) == State(0, (nan,))  # the same object, as tuples compare
    facts, values = a  # unpacks like the former named tuple
    assert (facts, values) == (1, (0.0, 1.0, 2.0))


def test_forced_chain_reaches_the_same_state_as_step_by_step_application() -> None:
    folder = REPO_ROOT / "tests" / "catalogue" / "counters"
    domain, problem = load_pair(folder / "domain.pddl", folder / "problem01.pddl")
    task = ground(domain, problem)
    for first in task.applicable(task.init):
        steps, end, cycled = task.follow_forced(task.init, first, lambda: None)
        state = task.init
        for index in steps:
            state = task.actions[index].apply(state)
        assert state == end and hash(state) == hash(end)
        assert not cycled or len(steps) > 1


_CYCLE = """
(define (domain ring) (:requirements :strips :negative-preconditions)
  (:predicates (a) (b) (c) (done))
  (:action ab :parameters () :precondition (and (a) (not (done))) :effect (and (b) (not (a))))
  (:action bc :parameters () :precondition (b) :effect (and (c) (not (b))))
  (:action ca :parameters () :precondition (c) :effect (and (a) (not (c)))))
"""


def test_forced_chain_detects_a_cycle() -> None:
    domain = parse_domain(_CYCLE)
    problem = parse_problem(
        "(define (problem p) (:domain ring) (:init (a)) (:goal (done)))", domain
    )
    task = ground(domain, problem)
    (first,) = task.applicable(task.init)
    steps, _, cycled = task.follow_forced(task.init, first, lambda: None)
    assert cycled and len(steps) <= 16


def test_values_hash_separates_states_that_move_units_between_variables() -> None:
    # Python's tuple hash is nearly additive in small numbers: a plain sum of
    # hash((var, value)) collided for most of these (farmland-like) states
    states = [
        tuple(float(x) for x in shares)
        for shares in itertools.product(range(9), repeat=6)
        if sum(shares) == 8
    ]
    assert len({values_hash(values) for values in states}) == len(states)
