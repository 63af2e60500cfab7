; Travelling costs; the metric asks for the cheapest route, not the shortest.
(define (domain roads)
  (:requirements :typing :action-costs)
  (:types city)
  (:predicates (at ?c - city) (road ?from ?to - city))
  (:functions (road-cost ?from ?to - city) - number
              (total-cost) - number)
  (:action travel
    :parameters (?from ?to - city)
    :precondition (and (at ?from) (road ?from ?to))
    :effect (and (not (at ?from)) (at ?to)
                 (increase (total-cost) (road-cost ?from ?to)))))
