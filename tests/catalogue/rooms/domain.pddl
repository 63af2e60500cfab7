; A robot visits rooms; locked rooms need a key that opens them; it holds one key at a time.
; Exercises negative, disjunctive, existential, universal and implied preconditions, equality,
; a type hierarchy and a constant.
(define (domain rooms)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :existential-preconditions :universal-preconditions :equality)
  (:types room key - object
          master-key - key)
  (:constants hall - room)
  (:predicates (robot-at ?r - room) (connected ?a ?b - room) (locked ?r - room)
               (opens ?k - key ?r - room) (holding ?k - key) (key-at ?k - key ?r - room)
               (visited ?r - room) (important ?r - room) (done))
  (:action move
    :parameters (?from ?to - room)
    :precondition (and (robot-at ?from)
                       (not (= ?from ?to))
                       (or (connected ?from ?to) (connected ?to ?from))
                       (or (not (locked ?to))
                           (exists (?k - key) (and (holding ?k) (opens ?k ?to)))))
    :effect (and (not (robot-at ?from)) (robot-at ?to) (visited ?to)))
  (:action pick
    :parameters (?k - key ?r - room)
    :precondition (and (robot-at ?r) (key-at ?k ?r)
                       (not (exists (?other - key) (holding ?other))))
    :effect (and (holding ?k) (not (key-at ?k ?r))))
  (:action drop
    :parameters (?k - key ?r ?here - room)
    :precondition (and (robot-at ?here) (= ?r ?here) (holding ?k))
    :effect (and (not (holding ?k)) (key-at ?k ?r)))
  (:action finish
    :parameters ()
    :precondition (and (robot-at hall)
                       (forall (?r - room) (imply (important ?r) (visited ?r))))
    :effect (done)))
