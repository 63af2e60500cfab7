"""The PDDL 2.1 language: lifted model, parser (text -> model), writer (model -> text)."""

from hriplan.pddl.diagnostics import PddlWarning
from hriplan.pddl.parser import load_domain, load_problem, parse_domain, parse_problem
from hriplan.pddl.writer import write_domain, write_problem

__all__ = [
    "PddlWarning",
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_problem",
    "write_domain",
    "write_problem",
]
