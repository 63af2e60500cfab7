"""Every class of PDDL error names file:line:col, the construct it is in and a hint."""

from __future__ import annotations

import random
import warnings

import pytest

from hriplan.errors import (
    HriplanError,
    PddlError,
    PddlSemanticError,
    PddlSyntaxError,
    UnsupportedFeatureError,
)
from hriplan.pddl import parse_domain, parse_problem

DOMAIN = """(define (domain d)
  (:requirements :typing :numeric-fluents)
  (:types place truck)
  (:constants depot - place)
  (:predicates (at ?t - truck ?p - place) (road ?a ?b - place))
  (:functions (fuel ?t - truck))
  (:action move
    :parameters (?t - truck ?a ?b - place)
    :precondition (and (at ?t ?a) (road ?a ?b) (> (fuel ?t) 0))
    :effect (and (not (at ?t ?a)) (at ?t ?b) (decrease (fuel ?t) 1))))
"""

PROBLEM = """(define (problem p) (:domain d)
  (:objects t1 t2 - truck a b - place)
  (:init (at t1 a) (road a b)
         (= (fuel t1) 3))
  (:goal (and (at t1 b))))
"""


def _domain_error(text: str) -> PddlError:
    with pytest.raises(PddlError) as caught, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parse_domain(text, file="d.pddl")
    return caught.value


def _problem_error(text: str) -> PddlError:
    domain = parse_domain(DOMAIN)
    with pytest.raises(PddlError) as caught, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parse_problem(text, domain, file="p.pddl")
    return caught.value


def _replace(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


DOMAIN_CASES = [
    # (old, new, kind, location, message, context, hint)
    (
        "(road ?a ?b) (>",
        "(raod ?a ?b) (>",
        PddlSemanticError,
        "9:36",
        "undefined predicate 'raod'",
        "(:action move)",
        "did you mean 'road'?",
    ),
    (
        "(at ?t ?b)",
        "(at ?t)",
        PddlSemanticError,
        "10:35",
        "predicate 'at' takes 2 arguments, got 1",
        "(:action move)",
        "declared as (at ?t - truck ?p - place)",
    ),
    (
        "(at ?t ?b)",
        "(at ?t ?c)",
        PddlSemanticError,
        "10:42",
        "undeclared variable '?c'",
        "(:action move)",
        "variables in scope: ?t ?a ?b",
    ),
    (
        "(road ?a ?b) (>",
        "(road ?a depo) (>",
        PddlSemanticError,
        "9:44",
        "undefined object or constant 'depo'",
        "(:action move)",
        "did you mean 'depot'?",
    ),
    (
        "(at ?t ?b)",
        "(at depot ?b)",
        PddlSemanticError,
        "10:39",
        "'depot' is of type place, but 'at' expects ?t - truck",
        "(:action move)",
        None,
    ),
    (
        "?a ?b - place)\n    :pre",
        "?a ?b - plase)\n    :pre",
        PddlSemanticError,
        "8:37",
        "undefined type 'plase'",
        "(:action move)",
        "did you mean 'place'?",
    ),
    (
        "(road ?a ?b - place))",
        "(road ?a ?b - place) (at ?x))",
        PddlSemanticError,
        "5:64",
        "predicate 'at' is declared twice",
        "(:predicates)",
        None,
    ),
    (
        "(:types place truck)",
        "(:types place truck place)",
        PddlSemanticError,
        "3:23",
        "type 'place' is declared twice",
        "(:types)",
        "line 3, column 11",
    ),
    (
        "(fuel ?t) 1",
        "(fule ?t) 1",
        PddlSemanticError,
        "10:57",
        "undefined function 'fule'",
        "(:action move)",
        "did you mean 'fuel'?",
    ),
    (
        "(> (fuel ?t) 0)",
        "(> (at ?t ?a) 0)",
        PddlSemanticError,
        "9:52",
        "undefined function 'at'",
        "(:action move)",
        "'at' is a predicate, not a function",
    ),
    (
        "(road ?a ?b) (>",
        "(fuel ?t) (>",
        PddlSemanticError,
        "9:36",
        "undefined predicate 'fuel'",
        "(:action move)",
        "'fuel' is a function",
    ),
    (
        "(:functions",
        "(:function",
        PddlSyntaxError,
        "6:3",
        "unknown section ':function'",
        None,
        "did you mean ':functions'",
    ),
    (
        ":effect",
        ":efect",
        PddlSyntaxError,
        "10:5",
        "unknown action key ':efect'",
        "(:action move)",
        "did you mean ':effect'?",
    ),
    (
        "(not (at ?t ?a))",
        "(not (at ?t ?a) (at ?t ?a))",
        PddlSyntaxError,
        "10:18",
        "'not' takes 1 argument, got 2",
        "(:action move)",
        "(not (predicate argument …))",
    ),
    (
        "(> (fuel ?t) 0)",
        "(> (fuel ?t) zero)",
        PddlSemanticError,
        "9:61",
        "expected a number or a function term, found 'zero'",
        "(:action move)",
        None,
    ),
    (
        "(decrease (fuel ?t) 1)",
        "(decrease (fuel ?t) 1) (> (fuel ?t) 1)",
        PddlSyntaxError,
        "10:69",
        "'>' is a condition, not an effect",
        "(:action move)",
        "(when condition effect)",
    ),
    (
        ":parameters (?t - truck ?a ?b - place)",
        ":parameters (?t - truck ?a ?t - place)",
        PddlSemanticError,
        "8:32",
        "variable '?t' is declared twice",
        "(:action move)",
        None,
    ),
]


@pytest.mark.parametrize(
    ("old", "new", "kind", "location", "message", "context", "hint"),
    DOMAIN_CASES,
    ids=[case[4] for case in DOMAIN_CASES],
)
def test_domain_errors(
    old: str,
    new: str,
    kind: type[PddlError],
    location: str,
    message: str,
    context: str | None,
    hint: str | None,
) -> None:
    error = _domain_error(_replace(DOMAIN, old, new))
    assert type(error) is kind
    assert f"{error.line}:{error.column}" == location
    assert str(error).startswith(f"d.pddl:{location}: {message}")
    assert error.file == "d.pddl"
    assert error.context == context
    if hint is None:
        return
    assert error.hint is not None and hint in error.hint


def test_duplicate_action_points_at_both() -> None:
    error = _domain_error(DOMAIN[:-2] + "\n  (:action move :parameters () :effect (and)))\n")
    assert (error.line, error.column) == (11, 12)
    assert error.message == "duplicate action 'move'"
    assert error.hint == "the first one is at line 7, column 3"


def test_duplicate_section() -> None:
    error = _domain_error(_replace(DOMAIN, "(:functions", "(:types place) (:functions"))
    assert (error.line, error.column, error.message) == (6, 3, "duplicate section '(:types'")
    assert error.hint is not None and "line 3, column 3" in error.hint


def test_stray_closing_parenthesis() -> None:
    error = _domain_error(DOMAIN + ")")
    assert isinstance(error, PddlSyntaxError)
    assert str(error) == (
        "d.pddl:11:1: unexpected ')': no '(' is open here\n"
        "  hint: delete this ')' or add the '(' it was meant to close"
    )


def test_unclosed_at_end_of_file_names_where_it_opened() -> None:
    error = _domain_error(DOMAIN.rstrip()[:-1])
    assert isinstance(error, PddlSyntaxError)
    assert str(error) == (
        "d.pddl:1:1: '(define' is never closed: the file ends before its ')'\n"
        "  hint: add the missing ')' for the list opened at line 1, column 1"
    )


def test_unclosed_inside_an_action_is_found_where_it_breaks_the_structure() -> None:
    error = _domain_error(_replace(DOMAIN, "(road ?a ?b) (>", "(road ?a ?b (>"))
    assert (error.line, error.column) == (9, 35)
    assert error.message == "predicate 'road' takes 2 arguments, got 3"
    assert error.hint is not None
    assert "the '(' at line 1, column 1 is never closed" in error.hint


def test_unclosed_action_before_the_next_one() -> None:
    text = _replace(DOMAIN, "(:action move", "(:action stay :parameters ()\n  (:action move")
    error = _domain_error(text)
    assert isinstance(error, PddlSyntaxError)
    assert (error.line, error.column) == (7, 3)
    assert error.message == "'(:action stay' is not closed before '(:action' at line 8, column 3"


@pytest.mark.parametrize(
    ("text", "location", "message"),
    [
        ("", "1:1", "empty file: expected (define (domain name) …)"),
        ("; only a comment\n", "1:1", "empty file"),
        ("(domain d)", "1:1", "expected (define (domain name) …)"),
        ("(define (problem p))", "1:9", "expected (domain name)"),
        (
            "(define (domain d) (:requirements :strips)) (x)",
            "1:45",
            "unexpected text after the end of the definition",
        ),
        (
            "(define (domain d) (:requirements strips))",
            "1:35",
            "'strips' is not a requirement (they start with ':')",
        ),
        ("(define (domain d) (:predicates (p ?x - )))", "1:39", "expected a type after '-'"),
        (
            "(define (domain d) (:predicates (p x)))",
            "1:36",
            "expected a variable (?name), found 'x'",
        ),
        (
            "(define (domain d) (:functions (f) - object))",
            "1:38",
            "function 'f' has result type 'object'",
        ),
    ],
)
def test_structural_errors(text: str, location: str, message: str) -> None:
    error = _domain_error(text)
    assert f"{error.line}:{error.column}" == location
    assert error.message.startswith(message)


PROBLEM_CASES = [
    (
        "(road a b)",
        "(road a c)",
        PddlSemanticError,
        "3:28",
        "undefined object or constant 'c'",
        "(:init)",
        "declare it in (:objects …)",
    ),
    (
        "(at t1 a)",
        "(at a t1)",
        PddlSemanticError,
        "3:14",
        "'a' is of type place, but 'at' expects ?t - truck",
        "(:init)",
        None,
    ),
    (
        "(at t1 a)",
        "(at t1)",
        PddlSemanticError,
        "3:10",
        "predicate 'at' takes 2 arguments, got 1",
        "(:init)",
        "(at ?t - truck ?p - place)",
    ),
    (
        "(and (at t1 b))",
        "(and (att t1 b))",
        PddlSemanticError,
        "5:16",
        "undefined predicate 'att'",
        "(:goal)",
        "did you mean 'at'?",
    ),
    (
        "a b - place",
        "a b t1 - place",
        PddlSemanticError,
        "2:31",
        "object 't1' is declared twice",
        "(:objects)",
        None,
    ),
    (
        "(= (fuel t1) 3)",
        "(= (fuel t1) 3) (= (fuel t1) 4)",
        PddlSemanticError,
        "4:26",
        "(fuel t1) is given two values",
        "(:init)",
        "line 4, column 10",
    ),
    (
        "(= (fuel t1) 3)",
        "(= (fuel t1) (fuel t2))",
        PddlSyntaxError,
        "4:23",
        "an initial value must be a number",
        "(:init)",
        None,
    ),
    (
        "(road a b)",
        "(road ?x b)",
        PddlSemanticError,
        "3:26",
        "undeclared variable '?x'",
        "(:init)",
        "only objects fit here",
    ),
    (
        "- truck",
        "- truk",
        PddlSemanticError,
        "2:21",
        "undefined type 'truk'",
        "(:objects)",
        "did you mean 'truck'?",
    ),
    (
        "(:goal (and (at t1 b)))",
        "(:goal (and (at t1 b))) (:metric minimise (fuel t1))",
        PddlSyntaxError,
        "5:36",
        "expected minimize or maximize, found 'minimise'",
        "(:metric)",
        "did you mean 'minimize'",
    ),
    (
        "(:goal (and (at t1 b)))",
        "(:goal (and (at t1 b))) (:metric minimize (fuel t9))",
        PddlSemanticError,
        "5:51",
        "undefined object or constant 't9'",
        "(:metric)",
        None,
    ),
    (
        "(:goal (and (at t1 b)))",
        "",
        PddlSyntaxError,
        "1:1",
        "the problem has no (:goal …)",
        None,
        None,
    ),
    (
        "(:init",
        "(:inits",
        PddlSyntaxError,
        "3:3",
        "unknown section ':inits'",
        None,
        "did you mean ':init'?",
    ),
    (
        "(road a b)",
        "(road a b) (and (road b a))",
        PddlSyntaxError,
        "3:31",
        "'and' cannot appear in :init",
        "(:init)",
        None,
    ),
]


@pytest.mark.parametrize(
    ("old", "new", "kind", "location", "message", "context", "hint"),
    PROBLEM_CASES,
    ids=[case[4] for case in PROBLEM_CASES],
)
def test_problem_errors(
    old: str,
    new: str,
    kind: type[PddlError],
    location: str,
    message: str,
    context: str | None,
    hint: str | None,
) -> None:
    error = _problem_error(_replace(PROBLEM, old, new))
    assert type(error) is kind
    assert str(error).startswith(f"p.pddl:{location}: {message}")
    assert error.context == context
    if hint is None:
        return
    assert error.hint is not None and hint in error.hint


def test_problem_file_given_as_domain() -> None:
    error = _domain_error(PROBLEM)
    assert error.message == "expected (domain name)"
    assert error.hint == "this is a problem file"


def test_unsupported_features_are_their_own_class() -> None:
    error = _domain_error(
        "(define (domain d)\n  (:requirements :durative-actions)\n"
        "  (:durative-action a :parameters () :duration (= ?duration 1)))"
    )
    assert isinstance(error, UnsupportedFeatureError)
    assert (error.line, error.column) == (3, 3)


def test_every_error_is_a_hriplan_error_and_prints_one_block() -> None:
    error = _domain_error(_replace(DOMAIN, "(road ?a ?b) (>", "(raod ?a ?b) (>"))
    assert isinstance(error, HriplanError)
    assert str(error) == (
        "d.pddl:9:36: undefined predicate 'raod'\n  in (:action move)\n  hint: did you mean 'road'?"
    )


def test_absurd_nesting_is_a_syntax_error_not_a_recursion_error() -> None:
    deep = "(and " * 5000 + ")" * 5000
    error = _domain_error(f"(define (domain d)\n (:action a :parameters () :precondition {deep}))")
    assert isinstance(error, PddlSyntaxError)
    assert error.message == "lists are nested more than 200 deep"
    assert error.line == 2


def test_nesting_below_the_limit_parses() -> None:
    deep = "(and " * 190 + ")" * 190
    domain = parse_domain(f"(define (domain d) (:action a :parameters () :precondition {deep}))")
    assert domain.actions[0].name == "a"


def test_reported_position_survives_any_layout() -> None:
    """Random whitespace, tabs, CRLF and comments between tokens: line:col stays exact."""
    rng = random.Random(3)
    layout = (
        "( define ( domain d ) ( :predicates ( p ?x ) ) ( :action a :parameters ( ?x )"
        " :precondition ( and ( p ?x ) ( Zzz ?x ) ) ) )"
    )
    tokens = layout.split(" ")
    separators = [" ", "\t", "\n", "  ; a comment (with parens)\n", "\r\n", " \n\t "]
    for _ in range(200):
        pieces = []
        for token in tokens:
            pieces.append(token)
            if token not in "()" or rng.random() < 0.5:
                pieces.append(rng.choice(separators))
        text = "".join(pieces)
        offset = text.index("Zzz")
        line = text.count("\n", 0, offset) + 1
        column = offset - (text.rfind("\n", 0, offset) + 1) + 1
        error = _domain_error(text)
        assert (error.line, error.column) == (line, column), repr(text)
        assert error.message == "undefined predicate 'zzz'"


def test_number_out_of_range() -> None:
    error = _problem_error(_replace(PROBLEM, "(= (fuel t1) 3)", "(= (fuel t1) 1e400)"))
    assert (error.line, error.column, error.message) == (4, 23, "number '1e400' is out of range")
    error = _domain_error(_replace(DOMAIN, "(> (fuel ?t) 0)", "(> (fuel ?t) -1e999)"))
    assert error.message == "number '-1e999' is out of range"


def test_extra_closing_parenthesis_inside_an_action_is_found_where_it_breaks_things() -> None:
    error = _domain_error(_replace(DOMAIN, "(at ?t ?a) (road ?a ?b)", "(at ?t ?a)) (road ?a ?b)"))
    assert (error.line, error.column) == (10, 5)
    assert error.message == "':effect' outside an action"
    assert error.hint is not None
    assert error.hint == "the (:action …) before it was closed too early (one ')' too many)"


def test_extra_closing_parenthesis_in_init_names_the_orphaned_fact() -> None:
    error = _problem_error(_replace(PROBLEM, "(:init (at t1 a)", "(:init at t1 a)"))
    assert (error.line, error.column) == (3, 19)
    assert error.message == "expected a section such as (:init …), found '(road'"
    assert error.hint is not None and "closed too early" in error.hint


def test_type_made_its_own_parent_explains_the_grouping_rule() -> None:
    error = _domain_error(
        _replace(DOMAIN, "(:types place truck)", "(:types place truck car - truck)")
    )
    assert (error.line, error.column) == (3, 17)
    assert error.message == "type 'truck' is declared as a subtype of itself"
    assert error.hint is not None
    assert "every name before '- truck' takes it as parent (place truck car)" in error.hint


def test_longer_type_cycle() -> None:
    error = _domain_error(
        _replace(DOMAIN, "(:types place truck)", "(:types place - truck truck - place)")
    )
    assert error.message == "cyclic type hierarchy: place - truck - place"
