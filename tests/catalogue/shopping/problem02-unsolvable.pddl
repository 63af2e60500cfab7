; Relaxed-solvable but numerically unsolvable: 5 + 3 = 8 < 4 + 6. A relaxation that ignores
; the money spent (decreases) believes both items affordable.
(define (problem shopping-short)
  (:domain shopping)
  (:objects apples bread - item)
  (:init (= (money) 5) (= (price apples) 4) (= (price bread) 6)
         (= (wage) 3) (= (shifts) 0) (= (max-shifts) 1))
  (:goal (and (bought apples) (bought bread))))
