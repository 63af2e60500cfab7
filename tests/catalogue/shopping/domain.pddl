; Buying costs money; a limited number of shifts earns more.
(define (domain shopping)
  (:requirements :typing :numeric-fluents :negative-preconditions)
  (:types item)
  (:predicates (bought ?i - item))
  (:functions (money) (price ?i - item) (wage) (shifts) (max-shifts))
  (:action buy
    :parameters (?i - item)
    :precondition (and (not (bought ?i)) (>= (money) (price ?i)))
    :effect (and (bought ?i) (decrease (money) (price ?i))))
  (:action work
    :parameters ()
    :precondition (< (shifts) (max-shifts))
    :effect (and (increase (money) (wage)) (increase (shifts) 1))))
