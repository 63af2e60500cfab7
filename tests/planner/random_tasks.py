"""Seeded random small PDDL tasks for the grounder and planner property tests.

Each task is PDDL text (parsed by the real parser), small enough for brute force:
2-4 objects of two types, unary/binary/nullary predicates (one of them static),
a bounded numeric counter per object, actions with negative, disjunctive,
existential, equality and numeric preconditions, conditional and ``forall``
effects.
"""

from __future__ import annotations

import random

DOMAIN_HEAD = """
(define (domain rnd)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions :equality
                 :existential-preconditions :universal-preconditions :conditional-effects
                 :numeric-fluents)
  (:types thing - object special - thing)
  (:predicates (p0) (p1 ?x - thing) (p2 ?x - thing ?y - thing) (s1 ?x - thing) (q1 ?x - thing))
  (:functions (f ?x - thing) (k))
"""


def _atom(rng: random.Random, params: list[str]) -> str:
    kind = rng.choice(["p0", "p1", "p1", "p2", "p2", "s1", "q1"])
    if kind == "p0":
        return "(p0)"
    if kind == "p2":
        return f"(p2 {rng.choice(params)} {rng.choice(params)})"
    return f"({kind} {rng.choice(params)})"


def _literal(rng: random.Random, params: list[str], typed: dict[str, str]) -> str:
    roll = rng.random()
    if roll < 0.35:
        return _atom(rng, params)
    if roll < 0.5:
        atom = _atom(rng, params)
        if "(q1" in atom and typed[atom.split()[1].rstrip(")")] != "special":
            atom = "(p0)"
        return f"(not {atom})"
    if roll < 0.6 and len(params) > 1:
        a, b = rng.sample(params, 2)
        return f"(not (= {a} {b}))" if rng.random() < 0.7 else f"(= {a} {b})"
    if roll < 0.72:
        return f"(or {_atom(rng, params)} {_atom(rng, params)})"
    if roll < 0.82:
        return f"(exists (?z - thing) (p2 {rng.choice(params)} ?z))"
    if roll < 0.87:
        return f"(forall (?z - special) (not (p2 ?z {rng.choice(params)})))"
    return f"(< (f {rng.choice(params)}) {rng.choice([1, 2])})"


def _effect(rng: random.Random, params: list[str]) -> str:
    parts = []
    for _ in range(rng.randint(1, 3)):
        roll = rng.random()
        atom = _atom(rng, params).replace("(s1", "(p1").replace("(q1", "(p1")
        if roll < 0.45:
            parts.append(atom)
        elif roll < 0.65:
            parts.append(f"(not {atom})")
        elif roll < 0.8:
            parts.append(f"(when {_atom(rng, params)} {atom})")
        elif roll < 0.9:
            parts.append(f"(forall (?w - thing) (when (p2 {rng.choice(params)} ?w) (p1 ?w)))")
        else:
            parts.append(f"(increase (f {rng.choice(params)}) 1)")
    return "(and " + " ".join(parts) + ")"


def random_task(seed: int) -> tuple[str, str]:
    """(domain text, problem text) for ``seed``."""
    rng = random.Random(seed)
    actions = []
    for index in range(rng.randint(2, 4)):
        arity = rng.randint(0, 2)
        types = [rng.choice(["thing", "thing", "special"]) for _ in range(arity)]
        params = [f"?a{i}" for i in range(arity)]
        typed = dict(zip(params, types, strict=True))
        usable = params or ["c0"]
        typed.setdefault("c0", "thing")
        pre = " ".join(_literal(rng, usable, typed) for _ in range(rng.randint(1, 3)))
        if any("(f " in part for part in [pre]) or rng.random() < 0.3:
            pre += f" (< (f {rng.choice(usable)}) 2)"
        decl = " ".join(f"{p} - {t}" for p, t in zip(params, types, strict=True))
        actions.append(
            f"  (:action act{index}\n    :parameters ({decl})\n"
            f"    :precondition (and {pre})\n    :effect {_effect(rng, usable)})\n"
        )
    domain = DOMAIN_HEAD + "  (:constants c0 - thing)\n" + "".join(actions) + ")\n"
    objects = ["c0"] + [f"o{i}" for i in range(rng.randint(1, 3))]
    specials = [o for o in objects[1:] if rng.random() < 0.5]
    init = []
    for obj in objects:
        if rng.random() < 0.4:
            init.append(f"(p1 {obj})")
        if rng.random() < 0.5:
            init.append(f"(s1 {obj})")
        if obj in specials and rng.random() < 0.7:
            init.append(f"(q1 {obj})")
        for other in objects:
            if rng.random() < 0.15:
                init.append(f"(p2 {obj} {other})")
        init.append(f"(= (f {obj}) {rng.choice([0, 0, 1])})")
    if rng.random() < 0.3:
        init.append("(p0)")
    init.append("(= (k) 1)")
    goal_parts = []
    for _ in range(rng.randint(1, 2)):
        roll = rng.random()
        obj = rng.choice(objects)
        if roll < 0.4:
            goal_parts.append(f"(p1 {obj})")
        elif roll < 0.6:
            goal_parts.append(f"(p2 {obj} {rng.choice(objects)})")
        elif roll < 0.75:
            goal_parts.append("(p0)")
        elif roll < 0.9:
            goal_parts.append(f"(not (p1 {obj}))")
        else:
            goal_parts.append(f"(>= (f {obj}) 1)")
    plain = [o for o in objects[1:] if o not in specials]
    object_decl = ""
    if plain:
        object_decl += " ".join(plain) + " - thing "
    if specials:
        object_decl += " ".join(specials) + " - special"
    problem = (
        f"(define (problem rnd{seed}) (:domain rnd)\n  (:objects {object_decl})\n"
        f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal_parts)})))\n"
    )
    return domain, problem
