; Logically unreachable: l1 and l2 share their only switch, so they are always both on or both off.
; The delete relaxation reaches the goal (press once; (not (on l2)) holds initially).
(define (problem lamps-coupled)
  (:domain lamps)
  (:objects s1 - switch l1 l2 - lamp)
  (:init (wired s1 l1) (wired s1 l2)
         (= (presses) 0) (= (max-presses) 5) (= (lit-count) 0))
  (:goal (and (on l1) (not (on l2)))))
