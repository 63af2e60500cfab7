"""The reader's optimistic fast path: the same models as the checked reader, or a fallback.

Every test compares against the checked reader itself (``parser._parse`` with the
builders), so a difference in what is accepted, in the model or in an action's
location shows up here; the diagnostics of inputs the fast path hands over are
checked at their exact line:col.
"""

from __future__ import annotations

import random
import re
import warnings
from collections.abc import Callable
from pathlib import Path

import pytest
from test_pddl_fuzz import _sources, mutate

from hriplan.errors import PddlError, PddlSemanticError
from hriplan.pddl import PddlWarning, parse_domain, parse_problem, parser
from hriplan.pddl._fastpath import _make, fast_domain, fast_problem
from hriplan.pddl.model import Atom, Domain, FluentRef, NumericInit, Problem, TypedName
from hriplan.pddl.writer import write_domain, write_problem

REPO_ROOT = Path(__file__).resolve().parents[2]
IPC_EXTRA = REPO_ROOT / "tests" / "ipc_extra"

DOMAIN = """(define (domain d)
  (:requirements :typing :numeric-fluents :negative-preconditions)
  (:types place truck)
  (:constants depot - place)
  (:predicates (at ?t - truck ?p - place) (road ?a ?b - place))
  (:functions (fuel ?t - truck))
  (:action move
    :parameters (?t - truck ?a ?b - place)
    :precondition (and (at ?t ?a) (road ?a ?b) (> (fuel ?t) 0) (not (at ?t depot)))
    :effect (and (not (at ?t ?a)) (at ?t ?b) (decrease (fuel ?t) 1))))
"""

PROBLEM = """(define (problem p) (:domain d)
  (:objects t1 t2 - truck a b - place)
  (:init
    (at t1 a)
    (road a b)
    (= (fuel t1) 3)
  )
  (:goal (and (at t1 b))))
"""


def _checked_domain(text: str, file: str | None = None) -> Domain:
    return parser._parse(
        text, file, "domain", lambda s, root, name: parser._DomainBuilder(s).build(root, name)
    )


def _checked_problem(text: str, domain: Domain, file: str | None = None) -> Problem:
    return parser._parse(
        text,
        file,
        "problem",
        lambda s, root, name: parser._ProblemBuilder(s, domain).build(root, name),
    )


def _outcome(call: Callable[[], object]) -> tuple[object, list[str]]:
    """The result (or the error's text) and the warnings' texts."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result: object = call()
        except PddlError as error:
            result = f"{type(error).__name__}: {error}"
    return result, [str(w.message) for w in caught]


def _same_domain(fast: Domain, checked: Domain) -> None:
    assert fast == checked
    assert repr(fast) == repr(checked)
    assert hash(fast) == hash(checked)
    assert fast.source == checked.source
    assert [a.location for a in fast.actions] == [a.location for a in checked.actions]


def _agree_domain(text: str, file: str = "d.pddl") -> bool:
    """The fast path gives the checked reader's domain or falls back; True if it did not."""
    checked, warned = _outcome(lambda: _checked_domain(text, file))
    try:
        fast, warning = fast_domain(text.lower(), file)
    except Exception:  # Fallback, or a surprise the reader also treats as one
        return False
    assert isinstance(checked, Domain), checked
    _same_domain(fast, checked)
    if warning is None:
        assert not warned, warned
    else:  # the one warning the fast path knows: parse_domain gives it as the checked reader
        assert len(warned) == 1, warned
        public, public_warned = _outcome(lambda: parse_domain(text, file))
        assert public_warned == warned
        assert isinstance(public, Domain)
        _same_domain(public, checked)
    return True


def _agree_problem(text: str, domain: Domain, file: str = "p.pddl") -> bool:
    checked, warned = _outcome(lambda: _checked_problem(text, domain, file))
    try:
        fast = fast_problem(text.lower(), domain, file)
    except Exception:
        return False
    assert not warned, warned
    assert isinstance(checked, Problem), checked
    assert fast == checked
    assert repr(fast) == repr(checked)
    assert hash(fast) == hash(checked)
    assert fast.source == checked.source
    return True


# ------------------------------------------------------------- the fast path is taken


def test_small_domain_and_problem_take_the_fast_path() -> None:
    assert _agree_domain(DOMAIN)
    domain = _checked_domain(DOMAIN)
    assert _agree_problem(PROBLEM, domain)


@pytest.mark.parametrize("task", ["barthel", "mmse", "getupgo", "rehab"])
def test_hri_tasks_take_the_fast_path(task: str) -> None:
    from hriplan.model import compile_task

    compiled = compile_task(task)
    domain_text = write_domain(compiled.domain)
    assert _agree_domain(domain_text, "hri.pddl")
    domain = _checked_domain(domain_text, "hri.pddl")
    assert _agree_problem(write_problem(compiled.problem), domain, f"{task}.pddl")


def test_shipped_hri_domain_takes_the_fast_path() -> None:
    from hriplan.model.domain import domain_path

    path = domain_path()
    assert _agree_domain(path.read_text(encoding="utf-8"), str(path))


def test_catalogue_and_ipc_files_agree() -> None:
    fast = 0
    sources = _sources()
    extra = sorted(p for p in IPC_EXTRA.iterdir() if (p / "domain.pddl").is_file())
    for folder in extra:
        problems = [p.read_text() for p in sorted(folder.glob("*.pddl")) if p.name != "domain.pddl"]
        sources.append((folder.name, (folder / "domain.pddl").read_text(), problems))
    for _, domain_text, problems in sources:
        fast += _agree_domain(domain_text)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PddlWarning)
            domain = _checked_domain(domain_text)
        for problem_text in problems:
            fast += _agree_problem(problem_text, domain)
    assert fast > 30  # most of them are read by the fast path


def _mutations_agree(seed: int, rounds: int) -> None:
    """What the fast path accepts, the checked reader accepts silently and identically."""
    rng = random.Random(seed)
    sources = _sources()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PddlWarning)
        domains = {name: _checked_domain(text) for name, text, _ in sources}
    accepted = 0
    for _ in range(rounds):
        name, domain_text, problems = rng.choice(sources)
        if problems and rng.random() < 0.5:
            accepted += _agree_problem(mutate(rng.choice(problems), rng), domains[name])
        else:
            accepted += _agree_domain(mutate(domain_text, rng))
    assert accepted > rounds // 100  # some mutations (say, two swapped facts) keep a file valid


@pytest.mark.parametrize("seed", range(3))
def test_mutated_files_agree_or_fall_back(seed: int) -> None:
    _mutations_agree(seed, rounds=300)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(100, 120))
def test_many_more_mutations_agree_or_fall_back(seed: int) -> None:
    _mutations_agree(seed, rounds=1000)


# ------------------------------------------------------------------- :init layouts


def _variants(text: str) -> list[str]:
    """The same problem laid out differently: all on one line, CRLF, comments, shared lines."""
    return [
        " ".join(text.split()),
        text.replace("\n", "\r\n"),
        text.replace("\n", " ; a comment (with a paren\n"),
        text.replace("(road a b)\n", "(road a b) ").replace("3)\n  )", "3))"),
        text.replace("(at t1 a)", "(at\n t1 a)").replace("(= (fuel t1) 3)", "(=(fuel t1)3)"),
        text.upper(),
        text.replace("(:init", "( :init"),
        text.replace("(:init\n", "(:init (at t2 b)\n"),
    ]


def test_init_layouts_give_the_same_problem() -> None:
    domain = _checked_domain(DOMAIN)
    expected = _checked_problem(PROBLEM, domain)
    for variant in _variants(PROBLEM):
        assert _agree_problem(variant, domain), variant
        problem = parse_problem(variant, domain)
        if "(at t2 b)" not in variant:
            assert problem == expected, variant


def test_a_second_init_or_an_init_in_the_goal_is_left_to_the_checked_reader() -> None:
    domain = _checked_domain(DOMAIN)
    twice = PROBLEM.replace("(:goal", "(:init (road b a))\n  (:goal")
    assert not _agree_problem(twice, domain)
    nested = PROBLEM.replace("(:goal (and (at t1 b)))", "(:goal (and (:init\n (at t1 b)\n)))")
    assert not _agree_problem(nested, domain)
    with pytest.raises(PddlError, match="duplicate section"):
        parse_problem(twice, domain, file="p.pddl")


# ---------------------------------------------- diagnostics come from the checked reader


def _problem_error(text: str) -> PddlError:
    domain = parse_domain(DOMAIN)
    with pytest.raises(PddlError) as caught:
        parse_problem(text, domain, file="p.pddl")
    return caught.value


@pytest.mark.parametrize(
    ("old", "new", "where", "message"),
    [
        ("(road a b)", "(road a c)", "p.pddl:5:13", "undefined object or constant 'c'"),
        ("(road a b)", "(road a t1)", "p.pddl:5:13", "'t1' is of type truck"),
        ("(road a b)", "(road a)", "p.pddl:5:5", "predicate 'road' takes 2 arguments"),
        ("(road a b)", "(rood a b)", "p.pddl:5:6", "undefined predicate 'rood'"),
        ("(= (fuel t1) 3)", "(= (fuel a) 3)", "p.pddl:6:14", "'a' is of type place"),
        ("(= (fuel t1) 3)", "(= (fuel t1) x)", "p.pddl:6:18", "an initial value must be a number"),
        ("    (road a b)\n", "    (road a b)\n    (= (fuel t1) 4)\n", "p.pddl:7:5", "given two"),
        ("t1 t2 - truck", "t1 t1 - truck", "p.pddl:2:16", "object 't1' is declared twice"),
        ("t1 t2 - truck", "t1 t2 - lorry", "p.pddl:2:21", "undefined type 'lorry'"),
        ("(road a b)", "(road a b))", "p.pddl:6:5", "expected a section such as (:init …)"),
        ("(road a b)", "(road a b", "p.pddl:3:3", "'(:init' is not closed before '(:goal'"),
        ("(road a b)", "(road a b) c", "p.pddl:5:16", "expected a fact in parentheses"),
    ],
)
def test_errors_in_fast_sections_keep_their_position(
    old: str, new: str, where: str, message: str
) -> None:
    assert old in PROBLEM
    error = _problem_error(PROBLEM.replace(old, new, 1))
    text = str(error)
    assert text.startswith(where + ":"), text
    assert message in text, text


def test_warnings_in_fast_sections_keep_their_position() -> None:
    domain = parse_domain(DOMAIN)
    text = PROBLEM.replace("    (road a b)\n", "    (road a b)\n    (road a b)\n")
    with pytest.warns(PddlWarning) as caught:
        problem = parse_problem(text, domain, file="p.pddl")
    assert [str(w.message) for w in caught] == [
        "p.pddl:6:5: fact (road a b) is listed twice (in (:init))"
    ]
    assert problem == parse_problem(PROBLEM, domain)


def test_domain_errors_and_warnings_come_from_the_checked_reader() -> None:
    with pytest.raises(PddlSemanticError) as caught:
        parse_domain(DOMAIN.replace("(road ?a ?b)", "(road ?a ?c)"), file="d.pddl")
    assert str(caught.value).startswith(
        "d.pddl:9:44: undeclared variable '?c'\n  in (:action move)"
    ), str(caught.value)
    undeclared = DOMAIN.replace(" :negative-preconditions", "")
    with pytest.warns(PddlWarning) as warned:
        parse_domain(undeclared, file="d.pddl")
    assert [str(w.message) for w in warned] == [
        "d.pddl:9:64: requirement :negative-preconditions is used but not declared"
    ]
    with pytest.warns(PddlWarning, match=r"d\.pddl:3:23: '-object' read as '- object'"):
        parse_domain(
            DOMAIN.replace("(:types place truck)", "(:types place truck -object)"), "d.pddl"
        )


def test_action_locations_match_the_checked_reader() -> None:
    text = DOMAIN.replace("  (:action move", "  ; (:action in a comment\n  (\n   :action move")
    assert _agree_domain(text)
    location = parse_domain(text, "d.pddl").actions[0].location
    assert location is not None
    assert (location.file, location.line, location.column) == ("d.pddl", 8, 3)


# ------------------------------------------------------------------- model objects


def test_objects_built_by_slots_equal_constructed_ones() -> None:
    atoms = _make(Atom, ["p", "q"], [("a",), ()])
    assert atoms == [Atom("p", ("a",)), Atom("q")]
    assert [hash(a) for a in atoms] == [hash(Atom("p", ("a",))), hash(Atom("q"))]
    assert repr(atoms[0]) == "Atom(predicate='p', args=('a',))"
    fluent = _make(FluentRef, ["f"], [("a",)])[0]
    init = _make(NumericInit, [fluent], [2.0])[0]
    assert init == NumericInit(FluentRef("f", ("a",)), 2.0)
    assert _make(TypedName, ["x"], [("object",)]) == [TypedName("x")]
    with pytest.raises(AttributeError):
        atoms[0].predicate = "r"  # type: ignore[misc]


def test_no_requirements_warns_as_the_checked_reader_does() -> None:
    text = "; a comment first\n  " + re.sub(r"\(:requirements[^)]*\)", "", DOMAIN)
    domain, warning = fast_domain(text.lower(), "d.pddl")
    assert warning == (
        "no :requirements section; assuming :negative-preconditions :numeric-fluents :typing"
    )
    assert _agree_domain(text)
    for _ in range(2):  # not cached: the warning comes again
        with pytest.warns(PddlWarning) as caught:
            assert parse_domain(text, "d.pddl") == domain
        assert [str(w.message) for w in caught] == ["d.pddl:2:3: " + warning]
    # a domain that uses no feature needs no requirements, and no warning
    plain = "(define (domain s) (:predicates (p)) (:action a :effect (p)))"
    assert fast_domain(plain, None)[1] is None
    assert _agree_domain(plain)


def test_mutated_one_fact_per_line_problems_agree_or_fall_back() -> None:
    rng = random.Random(7)
    domain = _checked_domain(DOMAIN)
    accepted = sum(_agree_problem(mutate(PROBLEM, rng), domain) for _ in range(400))
    assert accepted > 2


@pytest.mark.parametrize("name", ["3", "٣", "+1", ".5", "1e3"])
def test_numbers_as_names_are_left_to_the_checked_reader(name: str) -> None:
    """'٣' (an Arabic-Indic digit) is a number to the checked reader: not a name."""
    domain = _checked_domain(DOMAIN)
    objects = PROBLEM.replace("a b - place", f"a b {name} - place")
    assert not _agree_problem(objects, domain)
    with pytest.raises(PddlError, match="expected an object name"):
        parse_problem(objects, domain, file="p.pddl")
    constants = DOMAIN.replace("depot - place", f"depot {name} - place")
    assert not _agree_domain(constants)
    with pytest.raises(PddlError, match="expected a constant name"):
        parse_domain(constants, file="d.pddl")


def test_classes_that_cannot_be_built_by_slots_are_refused() -> None:
    from dataclasses import dataclass

    from hriplan.pddl._fastpath import _maker

    @dataclass(frozen=True, slots=True)
    class Checked:
        value: int

        def __post_init__(self) -> None:  # pragma: no cover - never run
            raise AssertionError

    @dataclass(slots=True)
    class Mutable:
        value: int

    for cls in (Checked, Mutable, int):
        with pytest.raises(TypeError, match="cannot be built by setting its slots"):
            _maker(cls)


def test_every_catalogue_file_takes_the_fast_path() -> None:
    """The catalogue is clean PDDL (no warnings): none of it may need the checked reader."""
    catalogue = REPO_ROOT / "tests" / "catalogue"
    folders = sorted(p for p in catalogue.iterdir() if (p / "domain.pddl").is_file())
    assert folders
    for folder in folders:
        domain_text = (folder / "domain.pddl").read_text()
        assert _agree_domain(domain_text), folder.name
        domain = _checked_domain(domain_text)
        for problem in sorted(folder.glob("*.pddl")):
            if problem.name != "domain.pddl":
                assert _agree_problem(problem.read_text(), domain), problem
