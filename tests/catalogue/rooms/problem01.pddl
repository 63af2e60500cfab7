; Fetch k1 from r3 to enter the locked, important r2, then come back to the hall.
(define (problem rooms-one-key)
  (:domain rooms)
  (:objects r1 r2 r3 - room k1 - key)
  (:init (robot-at hall) (visited hall)
         (connected hall r1) (connected r1 r2) (connected r3 r1)
         (locked r2) (opens k1 r2) (key-at k1 r3) (important r2))
  (:goal (done)))
