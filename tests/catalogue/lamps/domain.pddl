; Switches toggle every lamp wired to them (forall + when, read on the state before the action).
; Broken lamps never light up. A bounded press counter keeps the state space finite.
(define (domain lamps)
  (:requirements :typing :negative-preconditions :conditional-effects :numeric-fluents)
  (:types switch lamp)
  (:predicates (on ?l - lamp) (wired ?s - switch ?l - lamp) (broken ?l - lamp))
  (:functions (presses) (max-presses) (lit-count))
  (:action press
    :parameters (?s - switch)
    :precondition (< (presses) (max-presses))
    :effect (and (increase (presses) 1)
                 (forall (?l - lamp)
                   (and (when (and (wired ?s ?l) (on ?l))
                              (and (not (on ?l)) (decrease (lit-count) 1)))
                        (when (and (wired ?s ?l) (not (on ?l)) (not (broken ?l)))
                              (and (on ?l) (increase (lit-count) 1))))))))
