"""The offline voice loop: espeak-ng speaks, pocketsphinx hears, against per-act grammars."""

from __future__ import annotations

import asyncio
import io
import shutil
from collections.abc import Mapping
from pathlib import Path

import pytest

pytest.importorskip(
    "pocketsphinx", reason="the voice extra is not installed: pip install 'hriplan[voice]'"
)
if shutil.which("espeak-ng") is None or shutil.which("sox") is None:
    pytest.skip(
        "espeak-ng and sox are not installed (apt-get install espeak-ng sox)",
        allow_module_level=True,
    )

from hriplan.errors import RobotError
from hriplan.execution.session import PreparedTask, prepare, run_on_backend
from hriplan.model.answers import speech_grammar
from hriplan.model.answers.lang import ENGLISH, spoken
from hriplan.model.answers.year import YearKind
from hriplan.model.taskfile import AnswerSpec, OptionSpec
from hriplan.robots.base import Listen, Option
from hriplan.robots.voice import (
    Recognizer,
    Speaker,
    SpeechModelMissing,
    VoiceRobot,
    WavFolderAudio,
    grammar_of,
)
from hriplan.robots.voice.tts import pcm_to_wav

#: The voices the simulated patients speak with (espeak-ng variants): the default
#: run uses the first; ``-m slow`` measures all (see docs/robots.md for the table).
PATIENT_VOICES = ("en-us", "en-us+f3", "en-us+m3", "en-gb")

#: Speech that is none of the Barthel answers.
OUT_OF_GRAMMAR = (
    "the weather is lovely today",
    "I had soup for lunch",
    "my daughter visits on sundays",
    "hello",
    "I don't know",
    "can you repeat the question",
    "I need to think about it",
    "seven",
)


@pytest.fixture(scope="module")
def recognizer() -> Recognizer:
    return Recognizer("en")


@pytest.fixture(scope="module")
def barthel() -> PreparedTask:
    return prepare("barthel")


def barthel_items(prepared: PreparedTask) -> list[tuple[str, list[Option], Listen]]:
    """Per Barthel item: its act, its options, and the Listen (with its grammar) it gets."""
    items = []
    for name, act in prepared.script.acts.items():
        if act.answer_type != "option" or not act.options:
            continue
        listen = Listen(act_id=name, options=act.options, grammar=act.grammar,
                        grammar_exact=act.grammar_exact)  # fmt: skip
        items.append((name, list(act.options), listen))
    return items


def kind_listen(name: str, answer: AnswerSpec) -> Listen:
    """The Listen of an act with ``answer``, carrying the kind's English grammar."""
    return Listen(act_id=name, answer_type=answer.type, grammar=speech_grammar(answer, "en"),
                  grammar_exact=answer.type != "option")  # fmt: skip


# ------------------------------------------------------------------ grammars


def test_number_words_and_years() -> None:
    assert ENGLISH.spell(0) == "zero"
    assert ENGLISH.spell(84) == "eighty four"
    assert ENGLISH.spell(100) == "one hundred"
    assert ENGLISH.spell(2024) == "two thousand and twenty four"
    assert ENGLISH.spell(1250) == "one thousand two hundred and fifty"
    assert ENGLISH.spell(2004) == "two thousand and four"
    assert set(YearKind().spoken(1984, ENGLISH)) == {
        "one thousand nine hundred and eighty four",
        "one thousand nine hundred eighty four",
        "nineteen eighty four",
    }
    assert "twenty twenty four" in YearKind().spoken(2024, ENGLISH)
    assert "nineteen oh five" in YearKind().spoken(1905, ENGLISH)
    assert spoken("I'm 84, thanks!", ENGLISH) == "i'm eighty four thanks"


def test_option_grammar_drops_ambiguous_and_unknown_phrases(recognizer: Recognizer) -> None:
    options = [Option("a", "I need help"), Option("b", "I need help"), Option("c", "xyzzy plugh")]
    grammar = grammar_of(Listen(act_id="act", options=tuple(options)), known_word=recognizer.knows)
    assert grammar.phrases == {}
    assert any("means a and b" in reason for reason in grammar.dropped)
    assert any("xyzzy" in reason for reason in grammar.dropped)
    with pytest.raises(ValueError):
        grammar.jsgf()


def test_grammar_matching_rules() -> None:
    answer = AnswerSpec(type="option", options=[
        OptionSpec(id="own", text="I walk on my own with a stick"),
        OptionSpec(id="help", text="I need some help", synonyms={"en": ["help", "a lot of help"]}),
    ])  # fmt: skip
    grammar = grammar_of(kind_listen("act", answer))
    assert grammar.match("i need some help") == "help"
    assert grammar.match("a lot of help") == "help"
    assert grammar.match("help") is None  # one-word synonyms are not speech phrases
    assert grammar.match("i walk on my own with a") == "own"  # the last word clipped
    assert grammar.match("i walk on") is None  # too little of the phrase
    years = grammar_of(kind_listen("year", AnswerSpec(type="year")))
    assert years.match("nineteen eighty four") == "1984"
    assert years.match("nineteen eighty") == "1980"
    assert years.match("nineteen") is None
    days = grammar_of(kind_listen("day", AnswerSpec(type="weekday")))
    assert days.match("tuesday") == "tuesday"
    yes_no = grammar_of(kind_listen("c", AnswerSpec(type="yes_no")))
    assert (yes_no.match("yes please"), yes_no.match("that is wrong")) == ("yes", "no")
    with pytest.raises(ValueError):
        grammar_of(kind_listen("open", AnswerSpec(type="text")))


def test_spanish_has_no_recognition_model() -> None:
    with pytest.raises(SpeechModelMissing) as caught:
        Recognizer("es")
    assert "Spanish" in str(caught.value) or "'es'" in caught.value.message
    assert caught.value.hint and "touch or typing" in caught.value.hint


# ------------------------------------------------------------------ recognition


def recognition_table(
    barthel: PreparedTask, recognizer: Recognizer, voices: tuple[str, ...]
) -> dict[str, list[tuple[str, str, str | None]]]:
    """Per voice: (said, expected value, recognised value) for every Barthel option."""
    table: dict[str, list[tuple[str, str, str | None]]] = {voice: [] for voice in voices}
    for _act, options, listen in barthel_items(barthel):
        grammar = grammar_of(listen, known_word=recognizer.knows)
        assert set(grammar.phrases.values()) == {o.value for o in options}, grammar.dropped
        for voice in voices:
            speaker = Speaker(voice=voice)
            for option in options:
                result = recognizer.recognize(speaker.pcm(option.text), grammar)
                table[voice].append((option.text, option.value, result.value))
    return table


def test_recognition_accuracy_over_every_barthel_option(
    barthel: PreparedTask, recognizer: Recognizer
) -> None:
    heard = recognition_table(barthel, recognizer, PATIENT_VOICES[:1])[PATIENT_VOICES[0]]
    right = sum(expected == got for _, expected, got in heard)
    wrong = [h for h in heard if h[1] != h[2]]
    print(f"\nvoice loop ({PATIENT_VOICES[0]}): {right}/{len(heard)} Barthel answers recognised")
    assert len(heard) == 30
    assert right / len(heard) >= 0.95, wrong
    assert all(got is None for _, _, got in wrong), f"a wrong option was chosen: {wrong}"


@pytest.mark.slow
def test_recognition_accuracy_table_over_four_voices(
    barthel: PreparedTask, recognizer: Recognizer
) -> None:
    table = recognition_table(barthel, recognizer, PATIENT_VOICES)
    for voice, heard in table.items():
        right = sum(expected == got for _, expected, got in heard)
        print(f"\n{voice}: {right}/{len(heard)}", [h for h in heard if h[1] != h[2]])
        assert all(got in {None, expected} for _, expected, got in heard), voice
    best = [h for voice in PATIENT_VOICES[:2] for h in table[voice]]
    assert sum(e == g for _, e, g in best) / len(best) >= 0.95


def test_out_of_grammar_speech_never_becomes_an_answer(
    barthel: PreparedTask, recognizer: Recognizer
) -> None:
    speaker = Speaker(voice=PATIENT_VOICES[0])
    accepted = []
    for number, (act, _options, listen) in enumerate(barthel_items(barthel)):
        grammar = grammar_of(listen, known_word=recognizer.knows)
        # every item hears two of the off-topic sentences, in turn (all of them: -m slow)
        for text in (OUT_OF_GRAMMAR[(2 * number) % 8], OUT_OF_GRAMMAR[(2 * number + 1) % 8]):
            result = recognizer.recognize(speaker.pcm(text), grammar)
            if result.is_answer:
                accepted.append((act, text, result.text, result.confidence))
    assert accepted == []


def test_silence_is_no_answer(recognizer: Recognizer) -> None:
    grammar = grammar_of(kind_listen("c", AnswerSpec(type="yes_no")))
    assert recognizer.recognize(b"\x00\x00" * 16000, grammar).status == "no_answer"


# ------------------------------------------------------------------ the loop


class SynthesizedPatient:
    """Audio I/O of a patient who hears the robot and says the scripted option's text."""

    def __init__(self, answers: Mapping[str, str], voice: str = "en-us") -> None:
        self.answers = answers
        self.speaker = Speaker(voice=voice)
        self.heard: list[str] = []
        self.said: list[tuple[str, str]] = []

    def play(self, wav: bytes, text: str) -> None:
        assert wav[:4] == b"RIFF"
        self.heard.append(text)

    def capture(self, listen: Listen) -> bytes | None:
        texts = {o.value: o.text for o in listen.options}
        value = self.answers.get(listen.act_id, "yes" if not texts else next(iter(texts)))
        text = texts.get(value, value)
        self.said.append((listen.act_id, text))
        return self.speaker.pcm(text)


ANSWERS = {
    "feeding_a1": "needs_help",
    "bathing_a1": "dependent",
    "grooming_a1": "independent",
    "dressing_a1": "needs_help",
    "bowels_a1": "continent",
    "bladder_a1": "occasional_accident",
    "toilet_a1": "needs_help",
    "transfers_a1": "major_help",
    "mobility_a1": "walks_with_help",
    "stairs_a1": "unable",
}


def test_barthel_by_voice_scores_what_the_patient_said(
    barthel: PreparedTask, recognizer: Recognizer
) -> None:
    patient = SynthesizedPatient(ANSWERS, voice="en-us+f3")
    robot = VoiceRobot(patient, recognizer=recognizer)
    outcome = asyncio.run(run_on_backend(barthel, robot))
    assert outcome.outcome == "completed", (outcome.finish.reason, robot.recognitions)
    given = {a.act: (a.value, a.channel) for a in outcome.answers if a.value is not None}
    assert given == {act: (value, "speech") for act, value in ANSWERS.items()}
    expected = 0.0
    for act, value in ANSWERS.items():
        answer = barthel.compiled.act(act).answer
        assert answer is not None
        expected += next(o.points for o in answer.options if o.id == value)
    assert sum(float(dict(a.extra).get("points", 0)) for a in outcome.answers) == expected
    assert outcome.scores is not None and outcome.scores["total"] == expected
    assert "Which answer describes how you eat?" in patient.heard


def test_spanish_session_speaks_and_takes_typed_answers(tmp_path: Path) -> None:
    prepared = prepare("barthel", "es")
    typed = io.StringIO("".join(f"{n % 2 + 1}\n" for n in range(10)))
    notices = io.StringIO()
    robot = VoiceRobot(WavFolderAudio(tmp_path), typed_input=typed, notice_output=notices)
    outcome = asyncio.run(run_on_backend(prepared, robot))
    assert "no speech recognition model" in robot.notice and "typing" in robot.notice
    assert "[voice] no speech recognition model" in notices.getvalue()
    assert outcome.outcome == "completed", outcome.finish.reason
    assert {a.channel for a in outcome.answers} == {"typed"}
    spoken = sorted((tmp_path / "out").glob("*.wav"))
    assert len(spoken) > 20 and all(p.read_bytes()[:4] == b"RIFF" for p in spoken)


def test_wav_folder_reads_answers_in_order(tmp_path: Path) -> None:
    audio = WavFolderAudio(tmp_path)
    speaker = Speaker()
    audio.play(speaker.wav("hello", "en"), "hello")
    assert (tmp_path / "out" / "0001-say.wav").exists()
    pcm = speaker.pcm("I need some help")
    (tmp_path / "in" / "001.wav").write_bytes(pcm_to_wav(pcm))
    listen = Listen(act_id="x", timeout_s=0.3)
    assert audio.capture(listen) == pcm
    assert audio.capture(listen) is None  # consumed; nothing else within the timeout


def test_missing_espeak_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(RobotError) as caught:
        Speaker().wav("hello")
    assert caught.value.hint and "apt-get install espeak-ng" in caught.value.hint


class FailingSpeaker:
    """Audio that works for a while, then the device is unplugged."""

    def __init__(self, works_for: int) -> None:
        self.left = works_for

    def play(self, wav: bytes, text: str) -> None:
        self.left -= 1
        if self.left < 0:
            raise OSError("PortAudio: device unavailable")

    def capture(self, listen: Listen) -> bytes | None:
        return None


def test_audio_device_lost_mid_session_hands_over(
    barthel: PreparedTask, recognizer: Recognizer, tmp_path: Path
) -> None:
    from hriplan.execution.journal import Journal, read_journal

    robot = VoiceRobot(FailingSpeaker(5), recognizer=recognizer, audio_retry_delay_s=0.05)
    with Journal(tmp_path / "s.jsonl") as journal:
        outcome = asyncio.run(run_on_backend(barthel, robot, journal=journal))
    assert outcome.finish.handed_over, outcome.finish
    assert "audio device failed" in outcome.finish.reason
    contents = read_journal(tmp_path / "s.jsonl")
    assert contents.ended and contents.of_type("end")[0]["outcome"] == outcome.finish.outcome


@pytest.mark.slow
def test_out_of_grammar_table_over_four_voices(
    barthel: PreparedTask, recognizer: Recognizer
) -> None:
    accepted = []
    total = 0
    for voice in PATIENT_VOICES:
        speaker = Speaker(voice=voice)
        for act, _options, listen in barthel_items(barthel):
            grammar = grammar_of(listen, known_word=recognizer.knows)
            for text in OUT_OF_GRAMMAR:
                total += 1
                result = recognizer.recognize(speaker.pcm(text), grammar)
                if result.is_answer:
                    accepted.append((voice, act, text, result.text, round(result.confidence, 2)))
    print(f"\nout-of-grammar accepted: {len(accepted)}/{total}", accepted)
    assert accepted == []


class _SlowAudio:
    """Audio I/O whose playback and recording last until ``stop`` (a cancel).

    Like a real device's stop, ``stop`` ends only what is in progress when it is called:
    each playback or recording waits for a stop *after* its own start (a stop that came
    before it, woken late on a loaded machine, must not end the next recording)."""

    def __init__(self) -> None:
        import threading

        self.changed = threading.Condition()
        self.stops = 0

    def _until_stopped(self) -> None:
        with self.changed:
            started = self.stops
            self.changed.wait_for(lambda: self.stops > started, timeout=30)

    def play(self, wav: bytes, text: str) -> None:
        self._until_stopped()

    def capture(self, listen: Listen) -> bytes | None:
        self._until_stopped()
        return None

    def stop(self) -> None:
        with self.changed:
            self.stops += 1
            self.changed.notify_all()


def test_cancel_stops_playback_and_recognition(recognizer: Recognizer) -> None:
    """A sentence and a question cut short end ``failed {cancelled}`` at once."""
    import time

    from hriplan.robots.base import CANCELLED, Cancel, Failed, Say, SessionInfo

    audio = _SlowAudio()
    robot = VoiceRobot(audio, recognizer=recognizer)

    async def scenario() -> tuple[list[object], float]:
        await robot.connect(SessionInfo(session_id="s", task="barthel"))
        try:
            await robot.send(Say(text="A long sentence", id=1))
            await asyncio.sleep(0.3)
            started = time.monotonic()
            await robot.send(Cancel(target_id=1, reason="stop", id=2))
            first = await asyncio.wait_for(robot.receive(), 5)
            took = time.monotonic() - started
            options = (Option("yes", "Yes"), Option("no", "No"))
            await robot.send(Listen(act_id="feeding_a1", options=options, timeout_s=30, id=3))
            await asyncio.sleep(0.3)
            await robot.send(Cancel(target_id=3, reason="pause", id=4))
            second = await asyncio.wait_for(robot.receive(), 5)
            await robot.send(Cancel(target_id=3, id=5))  # already ended: ignored
            return [first, second], took
        finally:
            await robot.close()

    (first, second), took = asyncio.run(scenario())
    assert first == Failed(command_id=1, reason=CANCELLED)
    assert second == Failed(command_id=3, reason=CANCELLED)
    assert took < 1.0
    assert audio.stops == 2
