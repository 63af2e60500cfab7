; Tank volumes change by doubling (scale-up), halving (scale-down), adding and pouring.
(define (domain mixer)
  (:requirements :typing :numeric-fluents :negative-preconditions :equality)
  (:types tank)
  (:functions (volume ?t - tank) (max-volume ?t - tank))
  (:action double
    :parameters (?t - tank)
    :precondition (<= (* (volume ?t) 2) (max-volume ?t))
    :effect (scale-up (volume ?t) 2))
  (:action halve
    :parameters (?t - tank)
    :precondition (>= (/ (volume ?t) 2) 1)
    :effect (scale-down (volume ?t) 2))
  (:action add-one
    :parameters (?t - tank)
    :precondition (<= (+ (volume ?t) 1) (max-volume ?t))
    :effect (increase (volume ?t) 1))
  (:action pour
    :parameters (?from ?to - tank)
    :precondition (and (not (= ?from ?to))
                       (>= (volume ?from) 1)
                       (<= (+ (volume ?to) 1) (max-volume ?to)))
    :effect (and (decrease (volume ?from) 1) (increase (volume ?to) 1))))
