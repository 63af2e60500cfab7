; The goal holds in the initial state: the empty plan solves it.
(define (problem counters-already-there)
  (:domain counters)
  (:objects c0 c1 - counter)
  (:init (= (value c0) 1) (= (value c1) 2) (= (max-value) 3))
  (:goal (< (value c0) (value c1))))
