; Numerically unreachable: c0 >= 3 and c0 < c1 < c2 needs c2 >= 5, but counters stop at 4.
; A relaxation that ignores the upper bound (interval or FF-style) finds a relaxed plan.
(define (problem counters-over-the-top)
  (:domain counters)
  (:objects c0 c1 c2 - counter)
  (:init (= (value c0) 0) (= (value c1) 0) (= (value c2) 0) (= (max-value) 4))
  (:goal (and (>= (value c0) 3)
              (< (value c0) (value c1))
              (< (value c1) (value c2)))))
