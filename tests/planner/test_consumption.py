"""The consumption check of the relaxed plan (``RelaxedPlanHeuristic(resources=True)``):
a shortfall is paid by repeating the plan's own suppliers, whose consumption is checked
in turn (a transfer chain: produce at the mill, load, drive, unload at the depot)."""

from __future__ import annotations

from conftest import TESTS_DIR, load_pair

from hriplan.pddl.parser import parse_domain, parse_problem
from hriplan.planner.api import PlanStatus
from hriplan.planner.builtin import BuiltinPlanner
from hriplan.planner.grounding import ground
from hriplan.planner.heuristic import RelaxedPlanHeuristic
from hriplan.planner.task import GroundTask
from hriplan.planner.validate import validate_plan

TRANSFER = """
(define (domain transfer)
  (:requirements :typing :numeric-fluents)
  (:types place truck)
  (:predicates (at ?t - truck ?p - place) (mill ?p - place) (road ?a ?b - place))
  (:functions (stock ?p - place) (cargo ?t - truck) (cane ?p - place))
  (:action produce :parameters (?p - place)
    :precondition (and (mill ?p) (> (cane ?p) 0))
    :effect (and (increase (stock ?p) 1) (decrease (cane ?p) 1)))
  (:action load :parameters (?t - truck ?p - place)
    :precondition (and (at ?t ?p) (> (stock ?p) 0))
    :effect (and (decrease (stock ?p) 1) (increase (cargo ?t) 1)))
  (:action unload :parameters (?t - truck ?p - place)
    :precondition (and (at ?t ?p) (> (cargo ?t) 0))
    :effect (and (increase (stock ?p) 1) (decrease (cargo ?t) 1)))
  (:action drive :parameters (?t - truck ?a ?b - place)
    :precondition (and (at ?t ?a) (road ?a ?b))
    :effect (and (at ?t ?b) (not (at ?t ?a)))))
"""


def _problem(truck_at: str, cargo: int, depot_stock: int) -> str:
    return f"""
(define (problem three) (:domain transfer)
  (:objects mill depot - place truck - truck)
  (:init (mill mill) (road mill depot) (road depot mill) (at truck {truck_at})
    (= (stock mill) 0) (= (stock depot) {depot_stock}) (= (cargo truck) {cargo})
    (= (cane mill) 5) (= (cane depot) 0))
  (:goal (>= (stock depot) 3)))
"""


def _task(truck_at: str = "depot", cargo: int = 0, depot_stock: int = 0) -> GroundTask:
    domain = parse_domain(TRANSFER)
    return ground(domain, parse_problem(_problem(truck_at, cargo, depot_stock), domain))


def test_the_shortfall_is_paid_down_the_chain() -> None:
    # three units to the depot: the plain relaxation unloads the one unit it loaded
    # three times (6 steps); the check repeats the loads and then the production
    task = _task()
    plain = RelaxedPlanHeuristic(task).evaluate(task.init)
    checked = RelaxedPlanHeuristic(task, resources=True).evaluate(task.init)
    assert plain.value == 6
    assert checked.value == 10  # 3 produce, drive, 3 load, 3 unload (11 with the way back)
    steps = {str(task.actions[a].step): reps for a, reps in checked.relaxed_plan}
    assert steps["(load truck mill)"] == 3 and steps["(produce mill)"] == 3


def test_a_supplier_that_takes_from_a_short_quantity_is_not_chosen() -> None:
    # the truck at the mill with one unit: unloading it at the mill would refill the
    # mill's storage from the cargo that is short itself (a cycle); producing does not
    task = _task(truck_at="mill", cargo=1)
    checked = RelaxedPlanHeuristic(task, resources=True).evaluate(task.init)
    steps = {str(task.actions[a].step): reps for a, reps in checked.relaxed_plan}
    assert "(unload truck mill)" not in steps
    assert steps.get("(produce mill)", 0) >= 2


def test_progress_along_the_chain_lowers_the_value() -> None:
    # more units delivered: a lower value (the plain relaxation calls both 3 and 2 steps
    # away from the depot; the check tells the empty truck must go back)
    heuristic = RelaxedPlanHeuristic(_task(), resources=True)
    none_left = _task(truck_at="depot", cargo=0, depot_stock=2)
    two_on_board = _task(truck_at="depot", cargo=2, depot_stock=1)
    far = RelaxedPlanHeuristic(none_left, resources=True).evaluate(none_left.init).value
    near = RelaxedPlanHeuristic(two_on_board, resources=True).evaluate(two_on_board.init)
    assert near.value < far
    assert heuristic.evaluate(heuristic.task.init).value > far


def test_the_transfer_task_is_solved_with_a_valid_plan() -> None:
    domain = parse_domain(TRANSFER)
    problem = parse_problem(_problem("depot", 0, 0), domain)
    result = BuiltinPlanner(algorithm="lazy-gbfs").solve(domain, problem, timeout=30)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert validate_plan(domain, problem, result.plan).valid


def test_sugar_is_solved_by_best_first_search_with_the_check() -> None:
    # IPC-2023 sugar pfile01: before the repair, no plan in 60 s (lazy GBFS: 18199
    # evaluations in 60 s); Kairos's LAMA: 5644 evaluations; now about 1000
    folder = TESTS_DIR / "ipc_extra" / "sugar"
    domain, problem = load_pair(folder / "domain.pddl", folder / "pfile01.pddl")
    result = BuiltinPlanner().solve(domain, problem, timeout=60)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert validate_plan(domain, problem, result.plan).valid
    assert result.stats.counts["evaluated"] <= 5000


SWITCHING = """
(define (domain switching)
  (:requirements :typing :numeric-fluents)
  (:types mill brand)
  (:predicates (making ?m - mill ?b - brand))
  (:functions (changes ?m - mill) (stock ?b - brand))
  (:action switch :parameters (?m - mill ?from ?to - brand)
    :precondition (making ?m ?from)
    :effect (and (not (making ?m ?from)) (making ?m ?to) (decrease (changes ?m) 1)))
  (:action produce :parameters (?m - mill ?b - brand)
    :precondition (and (making ?m ?b) (> (changes ?m) 0))
    :effect (increase (stock ?b) 1)))
"""


def _switching(changes: int) -> GroundTask:
    domain = parse_domain(SWITCHING)
    problem = parse_problem(
        f"""
(define (problem one) (:domain switching)
  (:objects mill - mill white brown - brand)
  (:init (making mill white) (= (changes mill) {changes}) (= (stock white) 0)
    (= (stock brown) 0))
  (:goal (>= (stock brown) 1)))
""",
        domain,
    )
    return ground(domain, problem)


def test_spending_what_another_action_needs_costs_a_detour() -> None:
    # switching the mill spends its last change, which producing needs afterwards (IPC-2023
    # sugar: max-changing); the switch does not need it itself, so the check does not
    # grant the switch its own consumption
    for changes, extra in ((2, 0), (1, 1)):
        task = _switching(changes)
        value = RelaxedPlanHeuristic(task, resources=True).evaluate(task.init).value
        assert value == 2 + extra, changes
