; Relaxed-solvable but unsolvable: one key fits both doors and is consumed by the first.
(define (problem vault-one-key)
  (:domain vault)
  (:objects d1 d2 - door k1 - key)
  (:init (have k1) (fits k1 d1) (fits k1 d2))
  (:goal (and (open d1) (open d2))))
