"""hriplan.experiments."""
