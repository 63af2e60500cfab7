; A broken lamp stays off: l2 is broken, so pressing s1 and s2 lights exactly l1 and l3.
(define (problem lamps-broken)
  (:domain lamps)
  (:objects s1 s2 - switch l1 l2 l3 - lamp)
  (:init (wired s1 l1) (wired s1 l2) (wired s2 l2) (wired s2 l3) (broken l2)
         (= (presses) 0) (= (max-presses) 4) (= (lit-count) 0))
  (:goal (and (on l1) (on l3) (>= (lit-count) 2))))
