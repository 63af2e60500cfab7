; x moves in steps of two within [0, limit].
(define (domain parity)
  (:requirements :numeric-fluents)
  (:functions (x) (limit))
  (:action add-two
    :parameters ()
    :precondition (<= (+ (x) 2) (limit))
    :effect (increase (x) 2))
  (:action sub-two
    :parameters ()
    :precondition (>= (x) 2)
    :effect (decrease (x) 2)))
