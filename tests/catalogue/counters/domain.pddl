; Bounded counters: the goal is an ordering of counter values.
(define (domain counters)
  (:requirements :typing :numeric-fluents)
  (:types counter)
  (:functions (value ?c - counter) (max-value))
  (:action increment
    :parameters (?c - counter)
    :precondition (<= (+ (value ?c) 1) (max-value))
    :effect (increase (value ?c) 1))
  (:action decrement
    :parameters (?c - counter)
    :precondition (>= (value ?c) 1)
    :effect (decrease (value ?c) 1)))
