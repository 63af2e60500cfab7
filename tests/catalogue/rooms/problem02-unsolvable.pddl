; Logically unreachable: the only key to r2 lies inside r2.
(define (problem rooms-key-inside)
  (:domain rooms)
  (:objects r1 r2 - room k1 - key)
  (:init (robot-at hall) (visited hall)
         (connected hall r1) (connected r1 r2)
         (locked r2) (opens k1 r2) (key-at k1 r2) (important r2))
  (:goal (done)))
