; k1 opens r2, where the master key (which opens r2 and r3) lies; one key in hand at a time,
; so k1 must be dropped before the master key is picked up. Shortest plan: 10 steps.
(define (problem rooms-master-key)
  (:domain rooms)
  (:objects r1 r2 r3 - room k1 - key mk - master-key)
  (:init (robot-at hall) (visited hall)
         (connected hall r1) (connected r1 r2) (connected r1 r3)
         (locked r2) (locked r3)
         (opens k1 r2) (opens mk r2) (opens mk r3)
         (key-at k1 r1) (key-at mk r2)
         (important r2) (important r3))
  (:goal (and (done) (not (exists (?k - key) (holding ?k))))))
