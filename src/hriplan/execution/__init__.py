"""hriplan.execution."""
