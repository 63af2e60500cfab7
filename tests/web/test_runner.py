"""The web's use of the clinical scorer: the last usable answer per act counts."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

pytest.importorskip("sqlalchemy")

from hriplan.execution.executor import AnswerRecord
from hriplan.model.compiler import compile_task
from hriplan.web import runner


def test_scores_use_the_last_usable_answer_and_list_the_unanswered() -> None:
    compiled = compile_task("barthel", "en")
    prepared = SimpleNamespace(compiled=compiled, nominal_length=107)
    answers = [
        AnswerRecord("feeding", "feeding_a1", None, attempt=1),
        AnswerRecord("feeding", "feeding_a1", "independent", attempt=2),
        AnswerRecord("bathing", "bathing_a1", "independent", attempt=1),
        AnswerRecord("stairs", "stairs_a1", None, attempt=3),
    ]
    scores = runner.clinical_scores(prepared, answers, "en")
    assert scores is not None
    assert scores["total"] == 15 and scores["max_total"] == 100
    assert scores["band"] == "Total dependency"
    assert not scores["complete"] and "stairs.a1" in scores["unanswered"]
    feeding = next(item for item in scores["items"] if item["component"] == "feeding")
    assert feeding["attempts"] == 2 and feeding["points"] == 10
    outcome = SimpleNamespace(
        scores=scores,
        finish=SimpleNamespace(outcome="completed", reason="goal reached"),
        stats=SimpleNamespace(actions=120, replans=3),
    )
    result = runner.result_of(outcome, prepared)
    assert result["total"] == 15 and result["band"] == "Total dependency"
    assert result["items"] == {"feeding": 10, "bathing": 5}
    assert result["replans"] == 3 and result["outcome"] == "completed"
