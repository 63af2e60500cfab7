"""Vocabulary shared by the checked PDDL reader (:mod:`hriplan.pddl.parser`) and its fast path."""

from __future__ import annotations

import re

_NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")

TOTAL_TIME = "total-time"
TOTAL_COST = "total-cost"
# Deeper nesting is refused so that the recursive builder (and every later
# recursive walk of the model) stays far from Python's recursion limit.
MAX_DEPTH = 200

_DOMAIN_SECTIONS = (
    ":requirements",
    ":types",
    ":constants",
    ":predicates",
    ":functions",
    ":action",
)
_UNSUPPORTED_SECTIONS = {
    ":durative-action": "durative actions (PDDL 2.1 level 3)",
    ":derived": "derived predicates (PDDL 2.2)",
    ":constraints": "state-trajectory constraints (PDDL 3)",
    ":process": "processes (PDDL+)",
    ":event": "events (PDDL+)",
}
_PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
_PROBLEM_UNSUPPORTED = {":constraints": "state-trajectory constraints (PDDL 3)"}
# Section keywords that can only open a list directly under (define …).
_TOP_SECTIONS = frozenset(
    (*_DOMAIN_SECTIONS, *_UNSUPPORTED_SECTIONS, *_PROBLEM_SECTIONS, ":objects", ":init")
)
_ACTION_KEYS = (":parameters", ":precondition", ":effect")

_COMPARISONS: frozenset[str] = frozenset(("<", "<=", "=", ">=", ">"))
_ARITHMETIC: frozenset[str] = frozenset(("+", "-", "*", "/"))
_ASSIGNS: frozenset[str] = frozenset(("assign", "increase", "decrease", "scale-up", "scale-down"))
_CONNECTIVES = frozenset(("and", "or", "not", "imply", "exists", "forall", "when"))

# What each requirement switches on; composite requirements name several.
_REQUIREMENT_FEATURES: dict[str, tuple[str, ...]] = {
    ":strips": (),
    ":typing": (":typing",),
    ":negative-preconditions": (":negative-preconditions",),
    ":disjunctive-preconditions": (":disjunctive-preconditions",),
    ":equality": (":equality",),
    ":existential-preconditions": (":existential-preconditions",),
    ":universal-preconditions": (":universal-preconditions",),
    ":quantified-preconditions": (":existential-preconditions", ":universal-preconditions"),
    ":conditional-effects": (":conditional-effects",),
    ":numeric-fluents": (":numeric-fluents",),
    ":fluents": (":numeric-fluents",),
    ":action-costs": (":action-costs",),
    ":adl": (
        ":typing",
        ":negative-preconditions",
        ":disjunctive-preconditions",
        ":equality",
        ":existential-preconditions",
        ":universal-preconditions",
        ":conditional-effects",
    ),
    # Accepted so that files declaring them load; the constructs they enable
    # are rejected where they appear.
    ":durative-actions": (),
    ":duration-inequalities": (),
    ":continuous-effects": (),
    ":derived-predicates": (),
    ":timed-initial-literals": (),
    ":preferences": (),
    ":constraints": (),
    ":object-fluents": (),
}
