"""Exits with a failure status after a message on stderr."""

import sys

print("planner: out of memory while instantiating", file=sys.stderr)
sys.exit(7)
