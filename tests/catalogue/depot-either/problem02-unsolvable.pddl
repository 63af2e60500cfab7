; Numerically unreachable: two things to label, one label left.
(define (problem depot-one-label)
  (:domain depot-either)
  (:objects yard - place c1 - crate p1 - pallet)
  (:init (robot-at dock) (at c1 yard) (at p1 yard) (= (labels-left) 1))
  (:goal (and (labelled c1) (labelled p1))))
