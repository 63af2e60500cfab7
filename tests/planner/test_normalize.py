"""Disjunctive normal form: implied conjuncts are dropped (plotting's preconditions)."""

from __future__ import annotations

from conftest import IPC_DIR, load_pair

from hriplan.pddl.model import And, Atom, Or
from hriplan.planner.normalize import AtomLiteral, to_dnf


def _atom(name: str, *args: str) -> Atom:
    return Atom(name, tuple(args))


def _no_objects(types: object) -> list[str]:
    return []


def _literal_sets(cond: object) -> set[frozenset[str]]:
    return {
        frozenset(lit.atom.predicate for lit in c.literals if isinstance(lit, AtomLiteral))
        for c in to_dnf(cond, _no_objects)  # type: ignore[arg-type]
    }


def test_a_conjunct_implied_by_another_is_dropped() -> None:
    # (a | b) & (a | c) = a | a&c | b&a | b&c = a | b&c
    a, b, c = _atom("a"), _atom("b"), _atom("c")
    dnf = to_dnf(And((Or((a, b)), Or((a, c)))), _no_objects)
    assert _literal_sets(And((Or((a, b)), Or((a, c))))) == {frozenset("a"), frozenset("bc")}
    assert len(dnf) == 2


def test_a_plotting_row_gives_one_conjunct_per_choice_with_the_colour() -> None:
    # each cell holds the colour or nothing, and one of them holds the colour: the
    # 2^3 - 1 choices with at least one coloured cell, not 2^3 * 3 products
    cells = [(_atom(f"p{i}"), _atom(f"n{i}")) for i in range(3)]
    cond = And((*(Or(pair) for pair in cells), Or(tuple(p for p, _ in cells))))
    assert len(to_dnf(cond, _no_objects)) == 7


def test_drop_subsumed_keeps_the_order_and_an_equal_conjunction() -> None:
    from hriplan.planner.normalize import drop_subsumed

    a, b = _atom("a"), _atom("b")
    dnf = to_dnf(Or((And((a, b)), b, And((b, a)))), _no_objects)
    assert [[lit.atom.predicate for lit in c.literals] for c in dnf] == [["b"]]  # type: ignore[union-attr]
    assert drop_subsumed(dnf) == dnf


def test_plotting_preconditions_have_no_implied_disjuncts() -> None:
    domain, _ = load_pair(IPC_DIR / "plotting" / "domain.pddl", IPC_DIR / "plotting" / "p01.pddl")
    colours = ["g", "r", "n", "w"]
    total = 0
    for action in domain.actions:
        dnf = to_dnf(action.precondition, lambda types: colours)
        sets = [frozenset(c.literals) for c in dnf]
        assert not any(s < t for s in sets for t in sets), action.name
        total += len(dnf)
    assert total < 300  # 594 before implied conjuncts were dropped
