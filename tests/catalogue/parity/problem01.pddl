(define (problem parity-odd)
  (:domain parity)
  (:init (= (x) 1) (= (limit) 10))
  (:goal (= (x) 5)))
