"""The default search's portfolio step: a greedy best-first search that stalls (no new best
value for ``STALL_EXPANSIONS`` expansions) gives way to weighted A* (f = g + w·h), which
keeps the search complete and follows shorter paths across a plateau."""

from __future__ import annotations

import pytest

from hriplan.pddl.parser import parse_domain, parse_problem
from hriplan.planner.api import PlanStatus
from hriplan.planner.builtin import BuiltinPlanner
from hriplan.planner.grounding import ground
from hriplan.planner.search import SearchContext, SearchStalled, algorithms
from hriplan.planner.search.lazy_gbfs import lazy_gbfs
from hriplan.planner.task import GroundTask
from hriplan.planner.validate import validate_plan

# the IPC-2023 numeric track's expedition domain (Joan Espasa Arxer, after Ben Pathak):
# sleds spend a unit of supplies per move and can only carry a few, so they must leave
# supplies along the way; the relaxation ignores the spending, so every state of a sled
# that went back and forth looks the same
EXPEDITION = """
(define (domain expedition)
  (:requirements :typing :numeric-fluents)
  (:types sled waypoint - object)
  (:predicates (at ?s - sled ?w - waypoint) (is_next ?x - waypoint ?y - waypoint))
  (:functions (sled_supplies ?s - sled) (sled_capacity ?s - sled)
    (waypoint_supplies ?w - waypoint))
  (:action move_forwards :parameters (?s - sled ?w1 ?w2 - waypoint)
    :precondition (and (at ?s ?w1) (>= (sled_supplies ?s) 1) (is_next ?w1 ?w2))
    :effect (and (not (at ?s ?w1)) (at ?s ?w2) (decrease (sled_supplies ?s) 1)))
  (:action move_backwards :parameters (?s - sled ?w1 ?w2 - waypoint)
    :precondition (and (at ?s ?w1) (>= (sled_supplies ?s) 1) (is_next ?w2 ?w1))
    :effect (and (not (at ?s ?w1)) (at ?s ?w2) (decrease (sled_supplies ?s) 1)))
  (:action store_supplies :parameters (?s - sled ?w - waypoint)
    :precondition (and (at ?s ?w) (>= (sled_supplies ?s) 1))
    :effect (and (increase (waypoint_supplies ?w) 1) (decrease (sled_supplies ?s) 1)))
  (:action retrieve_supplies :parameters (?s - sled ?w - waypoint)
    :precondition (and (at ?s ?w) (>= (waypoint_supplies ?w) 1)
      (> (sled_capacity ?s) (sled_supplies ?s)))
    :effect (and (decrease (waypoint_supplies ?w) 1) (increase (sled_supplies ?s) 1))))
"""


def _expedition_text(waypoints: int, capacity: int) -> str:
    names = " ".join(f"w{i}" for i in range(waypoints + 1))
    supplies = " ".join(f"(= (waypoint_supplies w{i}) 0)" for i in range(1, waypoints + 1))
    chain = " ".join(f"(is_next w{i} w{i + 1})" for i in range(waypoints))
    return f"""
(define (problem trek) (:domain expedition)
  (:objects s0 s1 - sled {names} - waypoint)
  (:init (at s0 w0) (at s1 w0) (= (sled_capacity s0) {capacity}) (= (sled_capacity s1)
    {capacity}) (= (sled_supplies s0) 1) (= (sled_supplies s1) 1)
    (= (waypoint_supplies w0) 99) {supplies} {chain})
  (:goal (and (at s0 w{waypoints}) (at s1 w{waypoints}))))
"""


def _expedition(waypoints: int, capacity: int) -> GroundTask:
    domain = parse_domain(EXPEDITION)
    return ground(domain, parse_problem(_expedition_text(waypoints, capacity), domain))


def test_a_search_without_progress_raises_stalled() -> None:
    context = SearchContext(_expedition(5, 4))
    with pytest.raises(SearchStalled):
        lazy_gbfs(context, stall_after=20)


def test_weighted_search_is_complete() -> None:
    # a sled that can carry one unit never gets past the first waypoint, but the
    # relaxation (blind to spending) reaches the goal: only exhausting the states proves it
    context = SearchContext(_expedition(2, 1))
    assert not context.evaluate(context.task.init).dead_end
    assert lazy_gbfs(context, depth_weight=5.0) is None
    assert context.expanded > 1


def test_a_stalled_search_switches_to_weighted_a_star(monkeypatch: pytest.MonkeyPatch) -> None:
    # the threshold lowered so that the switch happens on a small trek; at the default
    # (5000), a 5-waypoint trek: greedy alone 24313 evaluations and a 1808-step plan,
    # with the switch 8999 and 30 steps
    monkeypatch.setattr(algorithms, "STALL_EXPANSIONS", 100)
    domain = parse_domain(EXPEDITION)
    problem = parse_problem(_expedition_text(4, 4), domain)
    result = BuiltinPlanner().solve(domain, problem, timeout=60)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert result.message == "found by wastar"
    assert validate_plan(domain, problem, result.plan).valid
    assert len(result.plan) <= 40
