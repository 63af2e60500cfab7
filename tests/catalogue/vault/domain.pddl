; Each key is used up when it unlocks a door.
(define (domain vault)
  (:requirements :strips :typing :negative-preconditions)
  (:types door key)
  (:predicates (have ?k - key) (open ?d - door) (fits ?k - key ?d - door))
  (:action unlock
    :parameters (?k - key ?d - door)
    :precondition (and (have ?k) (fits ?k ?d) (not (open ?d)))
    :effect (and (open ?d) (not (have ?k)))))
