"""Profiles, the adapted model, adaptation off = today, and a small evaluation."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hriplan.adaptation.policy import (
    DEFAULT_LISTEN_S,
    MIN_QUICK_ANSWERS,
    QUICK_LISTEN_FLOOR_S,
    decide,
)
from hriplan.adaptation.profiles import (
    Listen,
    PatientProfile,
    Rate,
    kinds_of,
    listens_of_journal,
)
from hriplan.adaptation.session import prepare_adapted, run_patient
from hriplan.adaptation.settings import ActAdaptation, Adaptation, AdaptationError
from hriplan.execution.journal import MemoryJournal
from hriplan.execution.session import prepare, run_simulated
from hriplan.model.compiler import compile_task
from hriplan.robots.sim import PatientTraits


@pytest.fixture(scope="module")
def mmse() -> object:
    return prepare("mmse", "en", today=dt.date(2026, 6, 1), now=dt.time(10, 0))


def test_beta_posterior_is_weak_and_calibrated() -> None:
    rate = Rate()
    assert rate.mean == pytest.approx(0.25)
    assert Rate(1, 0).mean < 0.5  # one bad listen does not rewrite the profile
    many = Rate(80, 20)
    assert many.mean == pytest.approx(81 / 104)
    assert many.prob_above(0.5) > 0.999
    assert Rate(2, 38).prob_above(0.5) < 0.001
    low, high = many.interval(0.9)
    assert low < many.mean < high


def test_profile_learns_round_trips_and_resets(tmp_path: Path) -> None:
    listens = [
        Listen("year", "year", "voice", answered=False, plausible=False, reason="not understood"),
        Listen("year", "year", "touch", answered=True, plausible=True, attempt=2),
    ]
    profile = PatientProfile("p1").learn(listens)
    assert profile.sessions == 1
    assert profile.kind("year").not_understood.hits == 1
    assert profile.channel("touch").hits == 1 and profile.channel("voice").misses == 1
    path = tmp_path / "p1.json"
    profile.save(path)
    assert PatientProfile.load(path) == profile
    assert profile.reset() == PatientProfile("p1")
    path.write_text(json.dumps({"version": 99}))
    with pytest.raises(AdaptationError):
        PatientProfile.load(path)


def test_settings_stay_within_clinical_limits() -> None:
    with pytest.raises(AdaptationError):
        ActAdaptation(volume=3.0)
    with pytest.raises(AdaptationError):
        ActAdaptation(listen_timeout_s=120.0)
    with pytest.raises(AdaptationError):
        ActAdaptation(channel="telepathy")


def test_adaptation_off_compiles_today_problem() -> None:
    today = compile_task("mmse").problem_text()
    assert compile_task("mmse", adaptation=None).problem_text() == today
    assert compile_task("mmse", adaptation=Adaptation()).problem_text() == today


def test_adaptation_off_session_is_today(mmse: object) -> None:
    assert prepare_adapted(mmse, Adaptation()) is mmse  # type: ignore[arg-type]
    today = run_simulated(mmse, seed=5)  # type: ignore[arg-type]
    again = run_patient(mmse, seed=5, traits=PatientTraits())  # type: ignore[arg-type]
    assert again.executed == today.executed
    assert [a.to_dict() for a in again.answers] == [a.to_dict() for a in today.answers]
    assert again.drive.robot_seconds == today.drive.robot_seconds


def test_adapted_plan_explains_the_adaptation(mmse: object) -> None:
    compiled = mmse.compiled  # type: ignore[attr-defined]
    act = compiled.act_by_id("year.a1").name
    adaptation = Adaptation(
        acts={act: ActAdaptation(listen_timeout_s=30.0, reasons=("answers time out",))},
        call_back_soon=True,
    )
    adapted = prepare_adapted(mmse, adaptation)  # type: ignore[arg-type]
    steps = [str(step) for step in adapted.nominal_plan]
    assert f"(communicate-and-execute-behavior year {act} adapt_{act})" in steps
    assert "(behavior_of_event" in adapted.compiled.problem_text()
    assert "call_patient_soon" in adapted.compiled.problem_text()
    journal = MemoryJournal()
    run_patient(adapted, seed=1, journal=journal)
    listens = [
        c for r in journal.records if r.get("type") == "action"
        for c in r["commands"] if c["type"] == "listen" and c["act_id"] == act
    ]  # fmt: skip
    assert listens and all(c["timeout_s"] == 30.0 for c in listens)
    # the texts and their order are those of the unadapted task
    plain = [s for s in (str(x) for x in mmse.nominal_plan) if "communicate" in s]  # type: ignore[attr-defined]
    ours = [s for s in steps if "communicate" in s]
    assert [s.split()[2].rstrip(")") for s in plain] == [s.split()[2].rstrip(")") for s in ours]


def test_policy_only_shortens_consistent_listens_and_adapts_hearing_loss(mmse: object) -> None:
    compiled = mmse.compiled  # type: ignore[attr-defined]
    kinds = kinds_of(compiled)
    buttons = {n for n, a in mmse.script.acts.items() if a.options}  # type: ignore[attr-defined]
    for traits, hearing in ((PatientTraits(), False), (PatientTraits(hearing=0.6), True)):
        profile = PatientProfile("p")
        for seed in (11, 12):
            journal = MemoryJournal()
            run_patient(mmse, seed=seed, traits=traits, journal=journal)  # type: ignore[arg-type]
            profile = profile.learn(listens_of_journal(journal.records, kinds))
        decision = decide(profile, compiled, buttons)
        assert not decision.is_empty
        assert any("not understood" in line for line in decision.summary()) is hearing
        if not hearing:  # voice, volume and calling back as today: only the listen is shorter
            assert not decision.call_back_soon
            for act in decision.acts.values():
                assert (act.channel, act.volume, act.speech_rate) == ("voice", 1.0, 1.0)
                assert act.listen_timeout_s is not None
                assert act.listen_timeout_s < DEFAULT_LISTEN_S


def test_small_evaluation_keeps_scores_and_items() -> None:
    from hriplan.experiments.adaptation import run_adaptation

    result = run_adaptation(patients_per_trait=1, sessions=2, resamples=100)
    assert result["sessions"] == 10
    assert result["consistent_score_changes"] == 0
    assert result["item_order_changes"] == 0
    assert len(result["duration_reduction_ci95"]) == 2
    assert set(result["duration_by_trait"]) == {"consistent", "hearing_loss", "slow",
                                                "tablet_averse", "wanderer"}  # fmt: skip
    # the first session has no profile; the second of a consistent patient may listen less
    assert result["consistent_adapted_sessions"] <= 1
    assert result["duration_by_trait"]["consistent"]["reduction"] >= 0.0
    assert result["rows"][0]["adaptation"] == []
    assert "ended_early" in result


@pytest.mark.slow
def test_full_evaluation_meets_the_bars(tmp_path: Path) -> None:
    from hriplan.experiments.adaptation import run_adaptation, write_outputs

    result = run_adaptation(patients_per_trait=6, sessions=4)
    write_outputs(result, tmp_path / "adaptation.json", None)
    assert result["consistent_score_changes"] == 0
    assert result["item_order_changes"] == 0
    assert result["missed_items_reduction_ci95"][0] > 0
    assert result["duration_reduction_ci95"][0] > 0  # stratified; pooled: docs/adaptation.md
    assert result["duration_same_items"]["reduction_ci95"][0] > 0
    assert result["consistent_adapted_sessions"] > 0
    assert result["duration_by_trait"]["consistent"]["reduction_ci95"][0] > 0


def test_cli_writes_the_report(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from hriplan.cli.main import app

    out = tmp_path / "adaptation.json"
    result = CliRunner().invoke(
        app,
        ["experiment", "adaptation", "--json", str(out), "--patients", "1", "--sessions", "1",
         "--plots", str(tmp_path / "plots")],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())
    for key in ("duration_reduction_ci95", "missed_items_reduction_ci95",
                "consistent_score_changes", "item_order_changes"):  # fmt: skip
        assert key in data
    assert data["item_order_changes"] == 0
    assert (tmp_path / "plots" / "adaptation_reductions.png").is_file()
    # without --plots the plot goes next to the JSON, never into the working directory
    beside = tmp_path / "elsewhere" / "report.json"
    command = ["experiment", "adaptation", "--json", str(beside), "--patients", "1"]
    result = CliRunner().invoke(app, [*command, "--sessions", "1"])
    assert result.exit_code == 0, result.output
    assert (beside.parent / "adaptation_reductions.png").is_file()
    bad = CliRunner().invoke(app, ["experiment", "adaptation", "--patients", "0"])
    assert bad.exit_code != 0


def test_profile_cli_learns_shows_and_resets(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from hriplan.cli.main import app

    runner = CliRunner()
    profile, journal = tmp_path / "p.json", tmp_path / "s.jsonl"
    simulated = runner.invoke(
        app, ["profile", "simulate", str(profile), "--hearing", "0.5", "--journal", str(journal)]
    )
    assert simulated.exit_code == 0, simulated.output
    learned = runner.invoke(app, ["profile", "learn", str(profile), str(journal)])
    assert learned.exit_code == 0, learned.output
    assert PatientProfile.load(profile).sessions == 2
    shown = runner.invoke(app, ["profile", "show", str(profile)])
    assert shown.exit_code == 0 and "not understood" in shown.output
    assert runner.invoke(app, ["profile", "reset", str(profile)]).exit_code == 0
    assert PatientProfile.load(profile).sessions == 0


def test_journal_listens_channel_reason_and_walk_away() -> None:
    records: list[dict[str, Any]] = [
        {"type": "session", "robot": "sim"},
        {"type": "action", "index": 1, "step": "(communicate-and-execute-behavior q a1 adapt_a1)",
         "commands": [{"type": "run_behavior", "name": "adapt",
                       "args": [["act", "a1"], ["channel", "touch"]]}]},
        {"type": "action", "index": 2, "step": "(receive-response q a1)", "commands": []},
        {"type": "percepts", "action_index": 2, "items": [{"type": "person_lost"}]},
        {"type": "answer", "component": "q", "act": "a1", "value": None, "channel": "",
         "attempt": 1, "no_answer": "nobody there"},
        {"type": "answer", "component": "q", "act": "a1", "value": "x", "plausible": True,
         "channel": "speech", "attempt": 2},
        {"type": "answer", "component": "q", "act": "other", "value": "y"},
    ]  # fmt: skip
    first, second = listens_of_journal(records, {"a1": "word"})
    assert (first.channel, first.answered, first.reason, first.walked_away) == (
        "touch",
        False,
        "nobody there",
        True,
    )
    assert (second.channel, second.plausible, second.attempt, second.walked_away) == (
        "voice",
        True,
        2,
        False,
    )
    assert first.latency_s is None  # virtual time is not in the journal


@given(
    st.lists(
        st.tuples(
            st.sampled_from(["year", "word", "yes_no"]),
            st.sampled_from(["voice", "touch"]),
            st.booleans(),
            st.booleans(),
            st.sampled_from(["", "timeout", "not understood"]),
            st.integers(1, 3),
        ),
        max_size=30,
    )
)
@settings(max_examples=40, deadline=None)
def test_profile_json_round_trip(rows: list[tuple[str, str, bool, bool, str, int]]) -> None:
    listens = [Listen(k, k, c, a, p, r, n) for k, c, a, p, r, n in rows]
    profile = PatientProfile("p").learn(listens).learn(listens[:3])
    again = PatientProfile.from_dict(json.loads(json.dumps(profile.to_dict())))
    assert again == profile
    for rate in (again.walk_away, *again.channels.values()):
        assert 0 < rate.mean < 1


def _profile(latencies: list[float], *, not_heard: int = 0, timeouts: int = 0) -> PatientProfile:
    """A profile of answered listens with ``latencies``, plus listens not heard / timed out."""
    listens = [Listen("number", "q", "voice", True, True, latency_s=s) for s in latencies]
    listens += [Listen("number", "q", "voice", False, False, "not understood")] * not_heard
    listens += [Listen("number", "q", "voice", False, False, "timeout")] * timeouts
    return PatientProfile("p").learn(listens)


def _listens_of(decision: Adaptation) -> set[float | None]:
    return {a.listen_timeout_s for a in decision.acts.values()}


def test_listen_follows_the_patients_latency(mmse: object) -> None:
    from hriplan.adaptation.policy import LONG_LISTEN_S

    compiled = mmse.compiled  # type: ignore[attr-defined]
    steady = [6.0 + 18.0 * i / 39 for i in range(40)]  # a slow responder: 6-24 s
    # time-outs frequent: at least the long listen, more when the latencies ask for it
    slow = decide(_profile(steady, timeouts=60), compiled)
    (listen,) = _listens_of(slow)
    assert listen is not None and LONG_LISTEN_S <= listen <= 30.0
    assert any("take up to" in line for line in slow.summary())
    # the long listen stopped the time-outs: the latencies alone keep it (no flip-flop)
    kept = decide(_profile(steady, timeouts=10), compiled)
    assert _listens_of(kept) == {listen}
    # latencies cut off by a 20 s listen put the quantile under 15 s: the longest answer
    # seen still keeps the listen above it (it does not shrink back session by session)
    censored = [6.0 + 6.0 * i / 37 for i in range(38)] + [19.0, 19.5]
    assert _listens_of(decide(_profile(censored), compiled)) == {20.5}
    # voice fails a quick patient: a listen just long enough, never below the clinical floor
    quick = [0.9 + 3.0 * i / 39 for i in range(40)]
    heard = decide(_profile(quick, not_heard=20), compiled)
    (short,) = _listens_of(heard)
    assert short is not None and 5.0 <= short < DEFAULT_LISTEN_S
    assert any("silence means not heard" in line for line in heard.summary())
    # quick answers alone, voice working: the quick listen (a consistent patient)
    assert _listens_of(decide(_profile(quick), compiled)) == {QUICK_LISTEN_FLOOR_S}


STAGES = {"motor", "drawing", "detection", "pose"}  # watched, not answered: slow does not apply


def test_trait_journal_carries_the_virtual_clock(mmse: object) -> None:
    kinds = kinds_of(mmse.compiled)  # type: ignore[attr-defined]
    journal = MemoryJournal()
    run_patient(mmse, seed=3, traits=PatientTraits(slow=True), journal=journal)  # type: ignore[arg-type]
    spoken = [x for x in listens_of_journal(journal.records, kinds) if x.kind not in STAGES]
    latencies = [x.latency_s for x in spoken if x.answered]  # answers by voice: 6-15 s
    assert latencies and all(s is not None and 6.0 <= s <= 15.0 + 0.2 for s in latencies)
    # a patient without traits: today's journal plus the virtual clock (today's session)
    plain, today = MemoryJournal(), MemoryJournal()
    run_patient(mmse, seed=3, traits=PatientTraits(), journal=plain)  # type: ignore[arg-type]
    run_simulated(mmse, seed=3, journal=today)  # type: ignore[arg-type]
    assert not any("robot_at" in r for r in today.records)
    assert all("robot_at" in r for r in plain.records if r["type"] in {"action", "percepts"})
    wall = {"robot_at", "at", "started_at", "planning_s"}  # wall-clock times

    def timeless(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        return [{k: v for k, v in r.items() if k not in wall} for r in records]

    assert timeless(plain.records) == timeless(today.records)


def test_slow_listen_never_outlasts_its_timeout() -> None:
    from hriplan.robots.base import AnswerGiven, Expect, NoAnswer, SessionInfo
    from hriplan.robots.base import Listen as ListenCommand
    from hriplan.robots.sim import ErrorModel, SimulatedRobot

    robot = SimulatedRobot(7, ErrorModel(person_lost=0.0, no_answer=0.3),
                           traits=PatientTraits(slow=True))  # fmt: skip
    robot.connect(SessionInfo(session_id="s", task="t", lang="en"))
    seen = set()
    for n in range(200):
        before = robot.now()
        (percept,) = robot.perform(
            ListenCommand(act_id=f"a{n}", expect=Expect.ANSWER, timeout_s=18.0, id=n)
        )
        took = robot.now() - before
        assert took <= 18.0 + 1e-9
        seen.add(type(percept))
        if isinstance(percept, AnswerGiven):
            assert took >= 6.0
    assert seen == {AnswerGiven, NoAnswer}


def test_touch_first_is_judged_by_how_it_went(mmse: object) -> None:
    from hriplan.adaptation.profiles import TOUCH_FIRST

    compiled = mmse.compiled  # type: ignore[attr-defined]
    buttons = {n for n, a in mmse.script.acts.items() if a.options}  # type: ignore[attr-defined]
    heard = [Listen("season", "q", "voice", False, False, "not understood")] * 20
    taps = [Listen("season", "q", "touch", True, True)] * 10
    voice = [Listen("season", "q", "voice", True, True)] * 10
    base = PatientProfile("p").learn(heard + taps + voice)
    assert any(a.channel == "touch" for a in decide(base, compiled, buttons).acts.values())
    # offered first, the tablet went unused: voice first again, whatever the taps said
    refused = [Listen("season", "q", "voice", False, False, "timeout", offered="touch")] * 10
    averse = base.learn(refused)
    assert averse.channel(TOUCH_FIRST).misses == 10
    assert all(a.channel == "voice" for a in decide(averse, compiled, buttons).acts.values())


def _answer_acts(compiled: Any) -> set[str]:
    """Acts answered by voice or touch, with no time limit (the quick listen's acts)."""
    from hriplan.model.answers import kind_of

    return {
        a.name
        for a in compiled.interaction.all_acts()
        if a.answer is not None and a.requires_response and not a.behavior
        and not a.answer.max_seconds and kind_of(a.answer.type).expect == "answer"
    }  # fmt: skip


def test_consistent_patient_gets_a_quick_listen_and_keeps_the_score(mmse: object) -> None:
    compiled = mmse.compiled  # type: ignore[attr-defined]
    kinds = kinds_of(compiled)
    profile = PatientProfile("p")
    for seed in (11, 12):
        journal = MemoryJournal()
        run_patient(mmse, seed=seed, traits=PatientTraits(), journal=journal)  # type: ignore[arg-type]
        profile = profile.learn(listens_of_journal(journal.records, kinds))
    decision = decide(profile, compiled)
    quick = _answer_acts(compiled)
    assert set(decision.acts) == quick  # every answered act, and only those
    assert _listens_of(decision) == {QUICK_LISTEN_FLOOR_S}
    line = decision.summary()[0]
    assert "in 95 % of" in line and f"instead of {DEFAULT_LISTEN_S:g} s" in line
    # seed 22: the patient walks away mid-session (the error model's 10 %), the hard case
    # for common random numbers: same answers, same score, shorter
    adapted = prepare_adapted(mmse, decision)  # type: ignore[arg-type]
    base_journal, journal = MemoryJournal(), MemoryJournal()
    plain = run_patient(mmse, seed=22, traits=PatientTraits(), journal=base_journal)  # type: ignore[arg-type]
    ours = run_patient(adapted, seed=22, traits=PatientTraits(), journal=journal,
                       adaptation=decision)  # fmt: skip
    lost = [r for r in base_journal.records if r["type"] == "percepts"
            and any(i.get("type") == "person_lost" for i in r.get("items") or ())]  # fmt: skip
    assert lost
    assert [a.to_dict() for a in ours.answers] == [a.to_dict() for a in plain.answers]
    assert ours.scores == plain.scores
    assert ours.drive.robot_seconds < plain.drive.robot_seconds
    listens = [c for r in journal.records if r["type"] == "action" for c in r["commands"]
               if c["type"] == "listen" and c["act_id"] in quick]  # fmt: skip
    assert listens and all(c["timeout_s"] == QUICK_LISTEN_FLOOR_S for c in listens)


def test_quick_listen_needs_enough_answers_and_spares_the_slowest(mmse: object) -> None:
    compiled = mmse.compiled  # type: ignore[attr-defined]
    quick = [1.0 + 3.0 * (i % 7) / 6 for i in range(MIN_QUICK_ANSWERS)]
    assert decide(_profile(quick[:-1]), compiled).is_empty  # one answer short: nothing
    assert _listens_of(decide(_profile(quick), compiled)) == {QUICK_LISTEN_FLOOR_S}
    # never shorter than the longest answer seen plus the grace
    once_late = decide(_profile([*quick, 8.2]), compiled)
    assert _listens_of(once_late) == {9.5}
    # a saving under a fifth of the listen is no reason to change the interaction
    assert decide(_profile([*quick, 11.5]), compiled).is_empty
    # watched acts (a drawing, a movement) keep the task's listen
    watched = {a.name for a in compiled.interaction.all_acts()
               if a.answer is not None and a.answer.type in {"motor", "drawing"}}  # fmt: skip
    assert watched and not watched & set(decide(_profile(quick), compiled).acts)


def test_quick_listen_leaves_timed_items_alone(tmp_path: Path) -> None:
    source = Path(__file__).parents[1] / "execution" / "data" / "mini.yaml"
    text = source.read_text(encoding="utf-8").replace(
        "answer: {type: year, correct: {today: year}, required: correct, points: 1}",
        "answer: {type: year, correct: {today: year}, required: correct, points: 1, "
        "max_seconds: 20}",
    )
    assert "max_seconds" in text
    timed = tmp_path / "timed.yaml"
    timed.write_text(text, encoding="utf-8")
    compiled = compile_task(timed)
    decision = decide(_profile([1.0 + 0.1 * i for i in range(30)]), compiled)
    year = next(a.name for a in compiled.interaction.all_acts()
                if a.answer is not None and a.answer.type == "year")  # fmt: skip
    assert year not in decision.acts
    assert decision.acts and _listens_of(decision) == {QUICK_LISTEN_FLOOR_S}


def test_configuring_an_adapted_act_is_no_moment_to_walk_away() -> None:
    from hriplan.robots.base import PersonLost, RunBehavior, SessionInfo
    from hriplan.robots.base import Say as SayCommand
    from hriplan.robots.sim import ErrorModel, SimulatedRobot

    def lost_at(adapt: bool) -> int:
        robot = SimulatedRobot(4, ErrorModel(person_lost=1.0), horizon=8)
        robot.connect(SessionInfo(session_id="s", task="t", lang="en"))
        for n in range(40):
            if adapt:
                robot.perform(RunBehavior(name="adapt", args=(("act", f"a{n}"),), id=2 * n))
            percepts = robot.perform(SayCommand(text="hello", act_id=f"a{n}", id=2 * n + 1))
            if any(isinstance(p, PersonLost) for p in percepts):
                return n
        raise AssertionError("the patient never left")

    assert lost_at(True) == lost_at(False)
