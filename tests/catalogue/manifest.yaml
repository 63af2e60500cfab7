# The test catalogue: every problem with its known solvability.
#
# Per problem:
#   domain / problem       paths relative to this folder
#   solvable               true if a plan exists, false if none does (proved by hand, see the
#                          comment at the top of each problem file)
#   shortest_plan_length   optional: the exact length of a shortest plan (by hand). A returned plan
#                          can never be shorter; a satisficing one may be longer.
#   features               what the problem exercises
#   note                   for unsolvable problems: why, and whether a relaxation is fooled
problems:
  counters/problem01:
    domain: counters/domain.pddl
    problem: counters/problem01.pddl
    solvable: true
    shortest_plan_length: 4
    features: [numeric, counters]
  counters/problem02:
    domain: counters/domain.pddl
    problem: counters/problem02.pddl
    solvable: true
    shortest_plan_length: 14
    features: [numeric, counters]
  counters/problem03-unsolvable:
    domain: counters/domain.pddl
    problem: counters/problem03-unsolvable.pddl
    solvable: false
    features: [numeric, counters, numerically-unreachable, relaxed-solvable]
    note: c0 >= 3 and c0 < c1 < c2 needs c2 >= 5 but counters stop at 4
  counters/problem04-trivial:
    domain: counters/domain.pddl
    problem: counters/problem04-trivial.pddl
    solvable: true
    shortest_plan_length: 0
    features: [numeric, empty-plan]
  fuel-logistics/problem01:
    domain: fuel-logistics/domain.pddl
    problem: fuel-logistics/problem01.pddl
    solvable: true
    shortest_plan_length: 4
    features: [numeric, typing-hierarchy, logistics]
  fuel-logistics/problem02:
    domain: fuel-logistics/domain.pddl
    problem: fuel-logistics/problem02.pddl
    solvable: true
    shortest_plan_length: 10
    features: [numeric, assign, capacity, fuel, logistics]
  fuel-logistics/problem03-unsolvable:
    domain: fuel-logistics/domain.pddl
    problem: fuel-logistics/problem03-unsolvable.pddl
    solvable: false
    features: [numeric, numerically-unreachable]
    note: the only road is 12 long and a full tank holds 10
  fuel-logistics/problem04-unsolvable:
    domain: fuel-logistics/domain.pddl
    problem: fuel-logistics/problem04-unsolvable.pddl
    solvable: false
    features: [numeric, numerically-unreachable]
    note: the package weighs 6, the truck carries 5
  lamps/problem01:
    domain: lamps/domain.pddl
    problem: lamps/problem01.pddl
    solvable: true
    shortest_plan_length: 2
    features: [conditional-effects, forall-effects, negative-goal, numeric-in-when]
  lamps/problem02-unsolvable:
    domain: lamps/domain.pddl
    problem: lamps/problem02-unsolvable.pddl
    solvable: false
    features: [conditional-effects, forall-effects, logically-unreachable, relaxed-solvable]
    note: l1 and l2 share their only switch, so they are always equal
  lamps/problem03:
    domain: lamps/domain.pddl
    problem: lamps/problem03.pddl
    solvable: true
    shortest_plan_length: 2
    features: [conditional-effects, forall-effects, negative-condition-in-when]
  rooms/problem01:
    domain: rooms/domain.pddl
    problem: rooms/problem01.pddl
    solvable: true
    shortest_plan_length: 8
    features: [negative, disjunctive, existential, universal, imply, equality, constants]
  rooms/problem02-unsolvable:
    domain: rooms/domain.pddl
    problem: rooms/problem02-unsolvable.pddl
    solvable: false
    features: [disjunctive, existential, logically-unreachable]
    note: the only key to r2 lies inside r2
  rooms/problem03:
    domain: rooms/domain.pddl
    problem: rooms/problem03.pddl
    solvable: true
    shortest_plan_length: 11
    features: [negative, disjunctive, existential, universal, equality, subtypes, negative-existential-goal]
  vault/problem01:
    domain: vault/domain.pddl
    problem: vault/problem01.pddl
    solvable: true
    shortest_plan_length: 2
    features: [strips, dead-ends]
  vault/problem02-unsolvable:
    domain: vault/domain.pddl
    problem: vault/problem02-unsolvable.pddl
    solvable: false
    features: [strips, logically-unreachable, relaxed-solvable]
    note: one key is consumed by the first door
  shopping/problem01:
    domain: shopping/domain.pddl
    problem: shopping/problem01.pddl
    solvable: true
    shortest_plan_length: 4
    features: [numeric, resources]
  shopping/problem02-unsolvable:
    domain: shopping/domain.pddl
    problem: shopping/problem02-unsolvable.pddl
    solvable: false
    features: [numeric, numerically-unreachable, relaxed-solvable]
    note: 5 + 3 = 8 < 4 + 6; ignoring decreases, both items look affordable
  parity/problem01:
    domain: parity/domain.pddl
    problem: parity/problem01.pddl
    solvable: true
    shortest_plan_length: 2
    features: [numeric, no-objects, numeric-equality-goal]
  parity/problem02-unsolvable:
    domain: parity/domain.pddl
    problem: parity/problem02-unsolvable.pddl
    solvable: false
    features: [numeric, numerically-unreachable, relaxed-solvable]
    note: from 0 in steps of two x stays even; intervals say 5 is reachable
  roads/problem01:
    domain: roads/domain.pddl
    problem: roads/problem01.pddl
    solvable: true
    shortest_plan_length: 1
    min_cost: 3
    features: [action-costs, metric]
  roads/problem02-unsolvable:
    domain: roads/domain.pddl
    problem: roads/problem02-unsolvable.pddl
    solvable: false
    features: [action-costs, metric, logically-unreachable, relaxed-solvable]
    note: one-way roads, none back to a
  mixer/problem01:
    domain: mixer/domain.pddl
    problem: mixer/problem01.pddl
    solvable: true
    shortest_plan_length: 4
    features: [numeric, scale-up, scale-down, multiplication, division]
  mixer/problem02:
    domain: mixer/domain.pddl
    problem: mixer/problem02.pddl
    solvable: true
    shortest_plan_length: 4
    features: [numeric, scale-up, equality]
  interview/problem01:
    domain: interview/domain.pddl
    problem: interview/problem01.pddl
    solvable: true
    shortest_plan_length: 12
    features: [hri-control-flow, numeric-position-equality, conditional-effects, counters]
  interview/problem02:
    domain: interview/domain.pddl
    problem: interview/problem02.pddl
    solvable: true
    shortest_plan_length: 13
    features: [hri-control-flow, events]
  interview/problem03:
    domain: interview/domain.pddl
    problem: interview/problem03.pddl
    solvable: true
    shortest_plan_length: 38
    features: [hri-control-flow, scale]
  interview/problem04-unsolvable:
    domain: interview/domain.pddl
    problem: interview/problem04-unsolvable.pddl
    solvable: false
    features: [hri-control-flow, numerically-unreachable, relaxed-solvable]
    note: the last component needs two responses but asks its question once
  interview/problem05:
    domain: interview/domain.pddl
    problem: interview/problem05.pddl
    solvable: true
    shortest_plan_length: 212
    features: [hri-control-flow, scale]
  depot-either/problem01:
    domain: depot-either/domain.pddl
    problem: depot-either/problem01.pddl
    solvable: true
    shortest_plan_length: 4
    features: [either, constants, universal, numeric]
  depot-either/problem02-unsolvable:
    domain: depot-either/domain.pddl
    problem: depot-either/problem02-unsolvable.pddl
    solvable: false
    features: [either, numeric, numerically-unreachable, relaxed-solvable]
    note: two things to label and a single label
