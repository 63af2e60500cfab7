"""Answers with a plan that uses the only key twice (invalid for vault/problem01)."""

print("(unlock k1 d2)\n(unlock k1 d1)")
