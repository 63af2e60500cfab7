; 3 -> 6 -> 12 by doubling, 20 -> 10 -> 5 by halving.
(define (problem mixer-double-halve)
  (:domain mixer)
  (:objects t1 t2 - tank)
  (:init (= (volume t1) 3) (= (max-volume t1) 16)
         (= (volume t2) 20) (= (max-volume t2) 20))
  (:goal (and (= (volume t1) 12) (= (volume t2) 5))))
