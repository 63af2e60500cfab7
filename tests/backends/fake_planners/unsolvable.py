"""Metric-FF's answer on a problem it proves unsolvable."""

print("ff: parsing domain file\n\nbest first search space empty! problem proven unsolvable.")
