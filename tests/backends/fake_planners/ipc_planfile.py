"""Writes an IPC plan to the file named by argv[3] (or plan.1, plan.2 with --anytime)."""

import sys
from pathlib import Path

plan_path = Path(sys.argv[3])
print("solving... (this line is not a plan step)")
if "--anytime" in sys.argv:
    Path(f"{plan_path}.1").write_text("(unlock k2 d2)\n; cost = 1\n")
    Path(f"{plan_path}.2").write_text("(unlock k1 d1)\n(unlock k2 d2)\n; cost = 2 (unit cost)\n")
else:
    plan_path.write_text(
        "; found by a fake planner\n0.000: (UNLOCK K1 D1) [1]\n1.000: (unlock k2 d2) [1]\n"
    )
