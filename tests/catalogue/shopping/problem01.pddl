; 5 + 2 shifts of 3 = 11 >= 4 + 6: work twice, buy both.
(define (problem shopping-enough)
  (:domain shopping)
  (:objects apples bread - item)
  (:init (= (money) 5) (= (price apples) 4) (= (price bread) 6)
         (= (wage) 3) (= (shifts) 0) (= (max-shifts) 2))
  (:goal (and (bought apples) (bought bread))))
