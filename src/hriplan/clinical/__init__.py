"""hriplan.clinical."""
