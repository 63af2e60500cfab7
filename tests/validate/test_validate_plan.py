"""The lifted plan validator: valid plans pass, each kind of broken plan names its failure."""

from __future__ import annotations

import random

import pytest

from hriplan.pddl.model import Atom, Domain, FluentRef, Problem
from hriplan.pddl.parser import parse_domain, parse_problem
from hriplan.planner.api import PlanStep
from hriplan.planner.planfile import parse_plan_text
from hriplan.planner.validate import (
    PlanSimulator,
    State,
    StepFailure,
    ValidationReport,
    simulate,
    validate_plan,
)

Logistics = tuple[Domain, Problem]

LOGISTICS = """
(define (domain fuel-trucks)
  (:requirements :typing :numeric-fluents :negative-preconditions :equality)
  (:types place vehicle - object truck - vehicle package)
  (:predicates (at ?v - vehicle ?p - place) (in ?k - package ?t - truck)
               (pkg-at ?k - package ?p - place) (road ?a ?b - place))
  (:functions (fuel ?t - truck) (distance ?a ?b - place) (delivered))
  (:action drive
    :parameters (?t - truck ?from ?to - place)
    :precondition (and (at ?t ?from) (road ?from ?to) (not (= ?from ?to))
                       (>= (fuel ?t) (distance ?from ?to)))
    :effect (and (not (at ?t ?from)) (at ?t ?to)
                 (decrease (fuel ?t) (distance ?from ?to))))
  (:action load
    :parameters (?k - package ?t - truck ?p - place)
    :precondition (and (pkg-at ?k ?p) (at ?t ?p))
    :effect (and (not (pkg-at ?k ?p)) (in ?k ?t)))
  (:action unload
    :parameters (?k - package ?t - truck ?p - place)
    :precondition (and (in ?k ?t) (at ?t ?p))
    :effect (and (not (in ?k ?t)) (pkg-at ?k ?p) (increase (delivered) 1))))
"""

LOGISTICS_PROBLEM = """
(define (problem deliver-one)
  (:domain fuel-trucks)
  (:objects a b c - place t1 - truck k1 - package)
  (:init (at t1 a) (pkg-at k1 a) (road a b) (road b c) (road b a)
         (= (fuel t1) 5) (= (distance a b) 2) (= (distance b c) 2) (= (distance b a) 2)
         (= (delivered) 0))
  (:goal (and (pkg-at k1 c)))
  (:metric minimize (+ (delivered) (total-time))))
"""

GOOD_PLAN = """
(load k1 t1 a)
(drive t1 a b)
(drive t1 b c)
(unload k1 t1 c)
"""


@pytest.fixture(scope="module")
def logistics() -> Logistics:
    domain = parse_domain(LOGISTICS)
    with pytest.warns(UserWarning, match="total-time"):
        problem = parse_problem(LOGISTICS_PROBLEM, domain)
    return domain, problem


def _check(logistics: Logistics, plan_text: str) -> ValidationReport:
    domain, problem = logistics
    return validate_plan(domain, problem, parse_plan_text(plan_text))


def test_valid_plan_reaches_goal_and_reports_metric(logistics: Logistics) -> None:
    report = _check(logistics, GOOD_PLAN)
    assert report.valid and report.goal_reached
    assert report.steps_executed == 4
    assert report.failed_step_index is None
    assert report.final_state.value("fuel", "t1") == 1.0
    assert report.final_state.holds("pkg-at", "k1", "c")
    assert not report.final_state.holds("in", "k1", "t1")
    assert report.metric_value == 1.0 + 4  # delivered + total-time (= steps)
    assert str(report).startswith("valid plan of 4 steps")


def test_unmet_precondition_names_step_and_atom(logistics: Logistics) -> None:
    report = _check(logistics, "(drive t1 a b)\n(unload k1 t1 b)\n")
    assert not report.valid
    assert report.failed_step_index == 1
    assert report.failed_step == PlanStep("unload", ("k1", "t1", "b"))
    assert report.reason == "precondition not satisfied"
    assert report.unmet_condition == "(in k1 t1)"
    assert report.steps_executed == 1
    assert "step 2 of 2 (unload k1 t1 b)" in str(report)


def test_unmet_numeric_precondition_shows_values(logistics: Logistics) -> None:
    report = _check(logistics, "(drive t1 a b)\n(drive t1 b a)\n(drive t1 a b)\n")
    assert report.failed_step_index == 2
    assert report.unmet_condition == (
        "(>= (fuel t1) (distance a b)) where (fuel t1) = 1, (distance a b) = 2"
    )


def test_equality_precondition(logistics: Logistics) -> None:
    domain, problem = logistics
    simulator = PlanSimulator(domain, problem)
    failure = simulator.check(simulator.initial_state(), PlanStep("drive", ("t1", "a", "a")))
    assert failure is not None
    # (road a a) is the first unmet conjunct; the equality test comes after it
    assert failure.condition == "(road a a)"


def test_goal_unmet(logistics: Logistics) -> None:
    report = _check(logistics, "(load k1 t1 a)\n(drive t1 a b)\n")
    assert not report.valid
    assert report.failed_step_index is None
    assert report.steps_executed == 2
    assert report.reason == "goal not reached"
    assert report.unmet_condition == "(pkg-at k1 c)"


@pytest.mark.parametrize(
    ("plan", "reason"),
    [
        ("(drive t1 a)", "action 'drive' takes 3 arguments, got 2"),
        ("(fly t1 a b)", "unknown action 'fly'"),
        ("(drive t1 a zz)", "unknown object 'zz'"),
        ("(drive k1 a b)", "argument 'k1' is of type package, but ?t must be truck"),
    ],
)
def test_bad_steps(logistics: Logistics, plan: str, reason: str) -> None:
    report = _check(logistics, plan)
    assert not report.valid
    assert report.failed_step_index == 0
    assert report.reason == reason


def test_arguments_are_case_insensitive(logistics: Logistics) -> None:
    report = _check(logistics, GOOD_PLAN.upper())
    assert report.valid


CONDITIONAL = """
(define (domain lamps)
  (:requirements :typing :conditional-effects :negative-preconditions :numeric-fluents
                 :universal-preconditions)
  (:types lamp)
  (:predicates (on ?l - lamp) (done))
  (:functions (a) (b) (presses) (ratio))
  (:action toggle
    :parameters (?l - lamp)
    :effect (and (when (on ?l) (not (on ?l)))
                 (when (not (on ?l)) (on ?l))
                 (increase (presses) 1)))
  (:action swap
    :parameters ()
    :effect (and (assign (a) (b)) (assign (b) (a))))
  (:action all-on
    :parameters ()
    :effect (forall (?l - lamp) (on ?l)))
  (:action keep
    :parameters (?l - lamp)
    :effect (and (not (on ?l)) (on ?l)))
  (:action finish
    :parameters ()
    :precondition (forall (?l - lamp) (on ?l))
    :effect (done))
  (:action divide
    :parameters ()
    :effect (assign (ratio) (/ (a) (presses))))
  (:action clash
    :parameters ()
    :effect (and (assign (a) 1) (increase (a) 1)))
  (:action shrink
    :parameters ()
    :effect (scale-down (b) (presses)))
)
"""

CONDITIONAL_PROBLEM = """
(define (problem p)
  (:domain lamps)
  (:objects l1 l2 - lamp)
  (:init (on l1) (= (a) 1) (= (b) 2) (= (presses) 0))
  (:goal (done)))
"""


@pytest.fixture(scope="module")
def lamps() -> PlanSimulator:
    domain = parse_domain(CONDITIONAL)
    return PlanSimulator(domain, parse_problem(CONDITIONAL_PROBLEM, domain))


def _run(simulator: PlanSimulator, text: str) -> ValidationReport:
    return validate_plan(simulator.domain, simulator.problem, parse_plan_text(text))


def _apply(simulator: PlanSimulator, state: State, step: PlanStep) -> State:
    outcome = simulator.apply(state, step)
    assert not isinstance(outcome, StepFailure), outcome
    return outcome


def test_conditional_effects_read_the_state_before_the_step(lamps: PlanSimulator) -> None:
    # If the second `when` saw the first one's result, (on l1) would come back.
    state = _apply(lamps, lamps.initial_state(), PlanStep("toggle", ("l1",)))
    assert not state.holds("on", "l1")
    state = _apply(lamps, state, PlanStep("toggle", ("l1",)))
    assert state.holds("on", "l1")
    assert state.value("presses") == 2


def test_numeric_right_hand_sides_read_the_state_before_the_step(lamps: PlanSimulator) -> None:
    state = _apply(lamps, lamps.initial_state(), PlanStep("swap"))
    assert state.value("a") == 2 and state.value("b") == 1


def test_add_wins_over_delete_of_the_same_atom(lamps: PlanSimulator) -> None:
    state = _apply(lamps, lamps.initial_state(), PlanStep("keep", ("l1",)))
    assert state.holds("on", "l1")


def test_universal_precondition_and_forall_effect(lamps: PlanSimulator) -> None:
    report = _run(lamps, "(finish)")
    assert report.failed_step_index == 0
    assert report.unmet_condition == "(on l2)"
    assert _run(lamps, "(all-on)\n(finish)").valid


def test_division_by_zero_fails_the_step(lamps: PlanSimulator) -> None:
    report = _run(lamps, "(divide)")
    assert report.failed_step_index == 0
    assert report.reason == "division by zero"
    assert report.unmet_condition == "(= (presses) 0)"
    assert _run(lamps, "(toggle l2)\n(divide)\n(all-on)\n(finish)").valid


def test_scale_down_by_zero_and_conflicting_assign_fail(lamps: PlanSimulator) -> None:
    assert _run(lamps, "(shrink)").reason == "scale-down of (b) by zero"
    assert _run(lamps, "(clash)").reason == "conflicting numeric effects on (a)"


def test_undefined_fluent_fails_the_step() -> None:
    domain = parse_domain(CONDITIONAL)
    problem = parse_problem(
        "(define (problem q) (:domain lamps) (:objects l1 - lamp) (:init) (:goal (done)))", domain
    )
    report = validate_plan(domain, problem, (PlanStep("toggle", ("l1",)),))
    assert report.failed_step_index == 0
    assert report.reason == "increase of undefined fluent (presses)"


def test_simulate_keeps_every_state(lamps: PlanSimulator) -> None:
    simulation = simulate(lamps.domain, lamps.problem, parse_plan_text("(toggle l1)\n(toggle l2)"))
    assert len(simulation.states) == 3
    assert simulation.states[0] == lamps.initial_state()
    assert Atom("on", ("l2",)) in simulation.states[2].atoms
    assert simulation.states[2].fluents[FluentRef("presses")] == 2
    assert not simulation.report.valid and simulation.report.reason == "goal not reached"


EXISTS_DOMAIN = """
(define (domain pick)
  (:requirements :typing :existential-preconditions :disjunctive-preconditions)
  (:types item)
  (:constants spare - item)
  (:predicates (have ?i - item) (red ?i - item) (ok))
  (:action check
    :parameters ()
    :precondition (or (exists (?i - item) (and (have ?i) (red ?i))) (have spare))
    :effect (ok)))
"""


def test_existential_quantifier_ranges_over_objects_and_constants() -> None:
    domain = parse_domain(EXISTS_DOMAIN)
    problem_text = (
        "(define (problem x) (:domain pick) (:objects i1 i2 - item) (:init {init}) (:goal (ok)))"
    )
    plan = (PlanStep("check"),)
    for init, valid in [
        ("(have i1) (red i2)", False),
        ("(have i2) (red i2)", True),
        ("(have spare)", True),
        ("(red spare) (have spare)", True),
    ]:
        problem = parse_problem(problem_text.format(init=init), domain)
        report = validate_plan(domain, problem, plan)
        assert report.valid is valid, init
    problem = parse_problem(problem_text.format(init="(red i1)"), domain)
    report = validate_plan(domain, problem, plan)
    assert report.unmet_condition == (
        "(or (exists (?i - item) (and (have ?i) (red ?i))) (have spare))"
    )


IMPLY_DOMAIN = """
(define (domain gate)
  (:requirements :typing :disjunctive-preconditions :negative-preconditions :numeric-fluents
                 :conditional-effects)
  (:types door)
  (:predicates (open ?d - door) (locked ?d - door) (alarm))
  (:functions (level) (cost))
  (:action pass
    :parameters (?d - door)
    :precondition (and (imply (locked ?d) (open ?d)) (or (open ?d) (> (level) 2)))
    :effect (and (forall (?o - door) (when (open ?o) (and (not (open ?o)) (increase (level) 1))))
                 (alarm))))
"""


def test_imply_or_and_forall_when() -> None:
    domain = parse_domain(IMPLY_DOMAIN)
    text = (
        "(define (problem p) (:domain gate) (:objects d1 d2 d3 - door)"
        " (:init (locked d1) (open d2) (open d3) (= (level) 0))"
        " (:goal (alarm)) (:metric minimize (cost)))"
    )
    problem = parse_problem(text, domain)
    simulator = PlanSimulator(domain, problem)
    start = simulator.initial_state()
    failure = simulator.check(start, PlanStep("pass", ("d1",)))
    assert failure is not None and failure.condition == "(open d1)"  # the implication's consequent
    assert simulator.check(start, PlanStep("pass", ("d2",))) is None
    after = _apply(simulator, start, PlanStep("pass", ("d2",)))
    # both open doors closed, each adding 1 (all read the state before the step)
    assert after.value("level") == 2
    assert not after.holds("open", "d2") and not after.holds("open", "d3")
    failure = simulator.check(after, PlanStep("pass", ("d3",)))
    assert failure is not None
    assert failure.condition == "(or (open d3) (> (level) 2)) where (level) = 2"
    report = validate_plan(domain, problem, (PlanStep("pass", ("d2",)),))
    assert report.valid and report.metric_value is None  # (cost) is never defined
    assert report.final_state.describe().splitlines() == [
        "(alarm)",
        "(locked d1)",
        "(= (level) 2)",
    ]


def test_random_steps_never_crash_the_validator(lamps: PlanSimulator) -> None:
    rng = random.Random(11)
    names = [*(a.name for a in lamps.domain.actions), "fly", "TOGGLE"]
    objects = ["l1", "l2", "L1", "nobody", "?x", ""]
    for _ in range(300):
        plan = tuple(
            PlanStep(
                rng.choice(names), tuple(rng.choice(objects) for _ in range(rng.randint(0, 2)))
            )
            for _ in range(rng.randint(0, 6))
        )
        report = _run_plan(lamps, plan)
        assert report.valid == (report.failed_step_index is None and report.goal_reached)
        if report.failed_step_index is not None:
            assert report.failed_step == plan[report.failed_step_index]
            assert report.reason
            assert report.steps_executed == report.failed_step_index


def _run_plan(simulator: PlanSimulator, plan: tuple[PlanStep, ...]) -> ValidationReport:
    return validate_plan(simulator.domain, simulator.problem, plan)
