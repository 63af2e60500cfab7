; Numerically unreachable: from 0 in steps of two, x is always even; interval relaxation says 5 is reachable.
(define (problem parity-even)
  (:domain parity)
  (:init (= (x) 0) (= (limit) 10))
  (:goal (= (x) 5)))
