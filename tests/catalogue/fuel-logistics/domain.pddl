; Trucks carry weighted packages on roads; driving burns fuel, refuelling only at stations.
(define (domain fuel-logistics)
  (:requirements :typing :numeric-fluents)
  (:types location locatable - object
          truck package - locatable)
  (:predicates (at ?x - locatable ?l - location)
               (in ?p - package ?t - truck)
               (road ?from ?to - location)
               (fuel-station ?l - location))
  (:functions (fuel ?t - truck)
              (fuel-capacity ?t - truck)
              (distance ?from ?to - location)
              (carried ?t - truck)
              (capacity ?t - truck)
              (weight ?p - package))
  (:action drive
    :parameters (?t - truck ?from ?to - location)
    :precondition (and (at ?t ?from) (road ?from ?to)
                       (>= (fuel ?t) (distance ?from ?to)))
    :effect (and (not (at ?t ?from)) (at ?t ?to)
                 (decrease (fuel ?t) (distance ?from ?to))))
  (:action refuel
    :parameters (?t - truck ?l - location)
    :precondition (and (at ?t ?l) (fuel-station ?l) (< (fuel ?t) (fuel-capacity ?t)))
    :effect (assign (fuel ?t) (fuel-capacity ?t)))
  (:action load
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?p ?l) (at ?t ?l)
                       (<= (+ (carried ?t) (weight ?p)) (capacity ?t)))
    :effect (and (not (at ?p ?l)) (in ?p ?t) (increase (carried ?t) (weight ?p))))
  (:action unload
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (in ?p ?t) (at ?t ?l))
    :effect (and (not (in ?p ?t)) (at ?p ?l) (decrease (carried ?t) (weight ?p)))))
