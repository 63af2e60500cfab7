"""Prints a vault plan the way Metric-FF does; fails unless it was given the vault files."""

import sys
from pathlib import Path

domain, problem = Path(sys.argv[1]).read_text(), Path(sys.argv[2]).read_text()
if "(domain vault)" not in domain or "(:domain vault)" not in problem:
    print("ff: this is not the vault domain", file=sys.stderr)
    sys.exit(1)
print("""
ff: parsing domain file
domain 'VAULT' defined
 ... done.

ff: search configuration is EHC, if that fails then  best-first on 1*g(s) + 5*h(s) where
    metric is  plan length

Cueing down from goal distance:    2 into depth [1]
                                   1            [1]
                                   0

ff: found legal plan as follows

step    0: UNLOCK K1 D1
        1: UNLOCK K2 D2

time spent:    0.00 seconds instantiating 3 easy, 0 hard action templates
               0.00 seconds total time
""")
