"""Grounding, search, plan validation and planner back ends."""
