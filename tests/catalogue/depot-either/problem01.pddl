; Label one crate and one pallet in the yard, then be back at the dock.
(define (problem depot-two-things)
  (:domain depot-either)
  (:objects yard - place c1 - crate p1 - pallet)
  (:init (robot-at dock) (at c1 yard) (at p1 yard) (= (labels-left) 2))
  (:goal (and (labelled c1) (labelled p1) (robot-at dock))))
