"""hriplan: automated planning for robot-driven clinical human-robot interaction."""

__version__ = "0.1.0"
