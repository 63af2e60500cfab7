; From (3 2 1) to a strictly increasing sequence; best is (1 2 3): 4 steps.
(define (problem counters-reverse-3)
  (:domain counters)
  (:objects c0 c1 c2 - counter)
  (:init (= (value c0) 3) (= (value c1) 2) (= (value c2) 1) (= (max-value) 6))
  (:goal (and (<= (+ (value c0) 1) (value c1))
              (<= (+ (value c1) 1) (value c2)))))
