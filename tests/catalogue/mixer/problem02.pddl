; t1 from 1 to exactly 8 (three doublings) and t2 non-empty.
(define (problem mixer-fill)
  (:domain mixer)
  (:objects t1 t2 - tank)
  (:init (= (volume t1) 1) (= (max-volume t1) 8)
         (= (volume t2) 0) (= (max-volume t2) 8))
  (:goal (and (= (volume t1) 8) (>= (volume t2) 1))))
