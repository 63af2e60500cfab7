; Logically unreachable: roads are one-way and none leads back to a.
(define (problem roads-one-way)
  (:domain roads)
  (:objects a b c - city)
  (:init (at a) (road a b) (road b c)
         (= (road-cost a b) 1) (= (road-cost b c) 1) (= (total-cost) 0))
  (:goal (and (at c) (at a)))
  (:metric minimize (total-cost)))
