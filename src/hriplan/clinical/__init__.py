"""Scoring and interpretation of each instrument (thresholds are data in the task files)."""

from hriplan.clinical.scoring import ItemScore, RecordedAnswer, ScoreReport, score_session

__all__ = ["ItemScore", "RecordedAnswer", "ScoreReport", "score_session"]
