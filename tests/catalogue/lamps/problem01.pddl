; s1 lights l1 l2, s2 toggles l2 l3: press s1 then s2.
(define (problem lamps-toggle)
  (:domain lamps)
  (:objects s1 s2 s3 - switch l1 l2 l3 - lamp)
  (:init (wired s1 l1) (wired s1 l2) (wired s2 l2) (wired s2 l3) (wired s3 l3)
         (= (presses) 0) (= (max-presses) 6) (= (lit-count) 0))
  (:goal (and (on l1) (not (on l2)) (on l3) (= (lit-count) 2))))
