; A robot labels crates and pallets; (either …) types on parameters, quantifiers and predicates.
(define (domain depot-either)
  (:requirements :typing :negative-preconditions :universal-preconditions :numeric-fluents)
  (:types crate pallet place)
  (:constants dock - place)
  (:predicates (at ?x - (either crate pallet) ?p - place)
               (labelled ?x - (either crate pallet))
               (robot-at ?p - place))
  (:functions (labels-left))
  (:action go
    :parameters (?from ?to - place)
    :precondition (robot-at ?from)
    :effect (and (not (robot-at ?from)) (robot-at ?to)))
  (:action label
    :parameters (?x - (either crate pallet) ?p - place)
    :precondition (and (robot-at ?p) (at ?x ?p) (not (labelled ?x)) (>= (labels-left) 1))
    :effect (and (labelled ?x) (decrease (labels-left) 1)))
  (:action close-shift
    :parameters ()
    :precondition (and (robot-at dock)
                       (forall (?x - (either crate pallet)) (labelled ?x)))
    :effect (robot-at dock)))
