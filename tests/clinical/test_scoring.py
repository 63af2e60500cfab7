"""Scores, bands and interpretations from the task files' data."""

from __future__ import annotations

import datetime as dt

import pytest

from hriplan.clinical import RecordedAnswer, score_session
from hriplan.model import compile_task
from hriplan.model.judge import AnswerContext

TODAY = dt.date(2026, 12, 13)  # a Sunday, in winter (northern hemisphere)
PLACE = {
    "country": "Spain",
    "region": "Andalucía",
    "city": "Málaga",
    "building": "Hospital Civil",
    "floor": "2",
}


@pytest.fixture(scope="module")
def barthel():
    return compile_task("barthel")


def test_barthel_independent_is_100(barthel) -> None:
    answers = {}
    for component in barthel.interaction.nominal_components:
        for act in component.directive_acts:
            answers[act.qualified_id] = act.answer.options[-1].id
    report = score_session(barthel, answers)
    assert report.total == 100 and report.max == 100
    assert report.band == "Independent"
    assert report.summary() == "Barthel index: 100/100 - Independent"


def test_barthel_band_and_items(barthel) -> None:
    answers = {
        "feeding.a1": "I need help to cut food",  # 5, matched by text
        "bathing.a1": "independent",  # 5
        "grooming.a1": 2,  # option number 2: 5
        "dressing.a1": "dependent",  # 0
        "bowels.a1": "continent",  # 10
        "bladder.a1": "occasional",  # 5
        "toilet.a1": "needs_help",  # 5
        "transfers.a1": "minor_help",  # 10
        "mobility.a1": "wheelchair",  # 5
        # stairs unanswered
    }
    report = score_session(barthel, answers)
    assert report.total == 50
    assert report.band == "Severe dependency"
    assert report.unanswered == ("stairs.a1",)
    recorded_none = score_session(barthel, {**answers, "stairs.a1": RecordedAnswer(raw=None)})
    assert recorded_none.unanswered == ("stairs.a1",) and recorded_none.total == 50
    assert {item.act: item.points for item in report.items}["feeding.a1"] == 5
    es = score_session(barthel, answers, lang="es")
    assert es.band == "Dependencia severa"


def test_mmse_like_total_with_education() -> None:
    mmse = compile_task("mmse")
    context = AnswerContext(today=TODAY, place=PLACE)
    answers = {
        "year.a1": "two thousand twenty six",
        "season.a1": "winter",
        "date.a1": "13",
        "weekday.a1": "Sunday",
        "month.a1": "November",  # wrong
        "country.a1": "spain",
        "region.a1": "Andalucia",
        "city.a1": "Malaga",
        "building.a1": "the hospital civil",
        "floor.a1": "second",  # not the configured "2": wrong
        "registration.words": RecordedAnswer("lemon, key and balloon", attempts=1),
        "attention.s1": "93",
        "attention.s2": "86",
        "attention.s3": "80",  # wrong (79)
        "attention.s4": "73",  # right from the previous answer (80 - 7)
        "attention.s5": "66",
        "recall.a1": "balloon, lemon",
        "naming_spoon.a1": "a spoon",
        "naming_glasses.a1": "glasses",
        "repetition.a1": "The green boat sails at noon",
        "command.a1": {"done": True, "steps": 2},
        "reading.a1": {"done": True},
        "writing.a1": "I like walking by the sea",
        "copying.a1": {"accepted": False},
    }
    report = score_session(mmse, answers, context=context, education_years=4)
    points = {item.act: item.points for item in report.items}
    assert points["month.a1"] == 0 and points["floor.a1"] == 0
    assert points["attention.s3"] == 0 and points["attention.s4"] == 1
    assert points["recall.a1"] == 2
    assert report.sections["orientation_time"] == 4
    assert report.sections["registration"] == 3
    assert report.total == 4 + 4 + 3 + 4 + 2 + 2 + 1 + 2 + 1 + 1 + 0
    assert report.band == "No cognitive impairment indicated"
    assert report.details["education_median"] == 22
    assert report.details["below_education_cutoff"] is False


def test_registration_scores_the_first_attempt_only() -> None:
    mmse = compile_task("mmse")
    late = score_session(
        mmse, {"registration.words": RecordedAnswer("lemon key balloon", attempts=2)}
    )
    assert late.sections["registration"] == 0


def test_timed_up_and_go() -> None:
    tug = compile_task("getupgo")
    detections = {
        "position.near_chair": RecordedAnswer(True, time_s=2.0),
        "position.seated": RecordedAnswer(True, time_s=6.0),
        "test.go": RecordedAnswer(True, time_s=20.0),
        "test.reached_line": RecordedAnswer(True, time_s=24.0),
        "test.turned": RecordedAnswer(True, time_s=26.0),
        "test.back": RecordedAnswer(True, time_s=30.0),
        "test.seated_again": RecordedAnswer(True, time_s=32.5),
    }
    report = score_session(tug, detections, observed_rating=3)
    assert report.total == 12.5
    assert report.band == "Increased fall risk"
    assert report.details["fall_risk"] is True
    assert report.details["rating_band"] == "Mildly abnormal"
    assert report.details["completed"] is True
    quick = dict(detections, **{"test.seated_again": RecordedAnswer(True, time_s=28.0)})
    assert score_session(tug, quick).details["fall_risk"] is False


def test_rehab_per_pose_success_and_hold() -> None:
    rehab = compile_task("rehab")
    arms_up = rehab.act_by_id("arms_up.hold").answer.pose
    good = {"left": arms_up.left.model_dump(), "right": arms_up.right.model_dump(), "held_s": 5.2}
    arms_side = rehab.act_by_id("arms_side.hold").answer.pose
    bad = {"left": arms_side.left.model_dump(), "right": {"shoulder_pitch": 40.0}, "held_s": 5.0}
    answers = {
        "arms_up.hold": RecordedAnswer(good, attempts=1),
        "arms_side.hold": RecordedAnswer(bad, attempts=3),
    }
    report = score_session(rehab, answers)
    poses = {pose["pose"]: pose for pose in report.details["poses"]}
    assert poses["arms_up"]["success"] is True and poses["arms_up"]["hold_s"] == 5.2
    assert poses["arms_side"]["success"] is False and poses["arms_side"]["wrong_arm"] == "right"
    assert poses["arms_side"]["tries"] == 3
    assert report.total == 1 and report.max == 6


def test_gds15_counts_depressive_answers() -> None:
    gds = compile_task("gds15")
    answers = {
        act.qualified_id: "yes" for c in gds.interaction.components for act in c.directive_acts
    }
    report = score_session(gds, answers)
    # "yes" is the depressive answer to 10 of the 15 items.
    assert report.total == 10
    assert report.band == "Moderate depression"
