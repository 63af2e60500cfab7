"""hriplan.model."""
