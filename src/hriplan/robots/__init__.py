"""hriplan.robots."""
