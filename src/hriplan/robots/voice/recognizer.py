"""Offline speech recognition of answers with pocketsphinx and a per-act grammar.

``Recognizer.recognize(pcm, grammar)`` returns a ``Recognition``: ``answer``
with the value the grammar maps the words to, ``no_answer`` when the audio
holds no speech, or ``not_plausible`` when there was speech but it is not one
of the grammar's phrases. Out-of-grammar speech never becomes an answer: the
grammar's decoder may force it onto a phrase's first words, and
``AnswerGrammar.match`` only accepts whole phrases (or a long phrase missing
its last word or so, never a number's prefix).

pocketsphinx ships an US English model only. For another language
``Recognizer`` raises ``SpeechModelMissing`` (a ``RobotError``) naming the
fallback: answers by touch or typing.
"""

from __future__ import annotations

import array
import hashlib
import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from hriplan.errors import RobotError
from hriplan.robots.voice.grammar import AnswerGrammar
from hriplan.robots.voice.tts import SAMPLE_RATE

Status = Literal["answer", "no_answer", "not_plausible"]

#: RMS (16-bit samples) below which a 10 ms frame counts as silence.
SILENCE_RMS = 300.0

#: Lowest (grammar − phone loop) score per frame for a phrase to count as heard.
#: Synthesised Barthel answers mostly score +6…+16 (a few short ones +0.8…+3);
#: off-topic speech forced onto a phrase mostly scores below 0 (docs/robots.md).
MIN_CONFIDENCE = 0.5

#: The phone loop hears at most this many phones per phone of the phrase. Over the
#: Barthel answers it hears 0.2…1.1 (it misses phones more than it adds them).
MAX_PHONE_RATIO = 1.15

#: Longest speech per phone of the phrase (s): about 80 words a minute. Slower
#: speakers need a higher ``max_seconds_per_phone``.
MAX_SECONDS_PER_PHONE = 0.15

#: Cepstral mean normalisation over each whole utterance: results do not depend
#: on what was heard before (pocketsphinx's default "live" mode adapts across
#: utterances, so the same answer could score differently later in a session).
CMN = "batch"

#: Minimum speech (s) for an utterance to count as spoken at all.
MIN_SPEECH_S = 0.15


class SpeechModelMissing(RobotError):
    """No recognition model for the session's language."""


@dataclass(frozen=True, slots=True)
class Recognition:
    """What the recogniser made of one utterance."""

    status: Status
    value: str | None = None
    text: str = ""
    speech_s: float = 0.0
    seconds: float = 0.0
    confidence: float = 0.0

    @property
    def is_answer(self) -> bool:
        return self.status == "answer"


def speech_seconds(pcm: bytes, *, frame_s: float = 0.01, threshold: float = SILENCE_RMS) -> float:
    """Seconds of 10 ms frames louder than ``threshold`` (a simple energy detector)."""
    samples = array.array("h")
    samples.frombytes(pcm[: len(pcm) - len(pcm) % 2])
    if os.sys.byteorder != "little":  # type: ignore[attr-defined]
        samples.byteswap()
    step = max(1, int(SAMPLE_RATE * frame_s))
    loud = 0
    for start in range(0, len(samples), step):
        frame = samples[start : start + step]
        if frame and math.sqrt(sum(s * s for s in frame) / len(frame)) > threshold:
            loud += 1
    return loud * frame_s


def model_paths(lang: str) -> tuple[Path, Path]:
    """The acoustic model folder and dictionary for ``lang``, or ``SpeechModelMissing``."""
    try:
        import pocketsphinx  # type: ignore[import-untyped]
    except ImportError as error:
        raise RobotError(
            f"speech recognition unavailable: {error}",
            hint="install the voice extra: pip install 'hriplan[voice]'",
        ) from error
    if lang != "en":
        raise SpeechModelMissing(
            f"no speech recognition model for language {lang!r}: pocketsphinx ships English only",
            hint="the patient answers by touch or typing; the robot still speaks "
            f"{lang!r} through espeak-ng",
        )
    root = Path(pocketsphinx.get_model_path()) / "en-us"
    return root / "en-us", root / "cmudict-en-us.dict"


class Recognizer:
    """A pocketsphinx decoder with one named search per grammar (thread-safe)."""

    def __init__(
        self,
        lang: str = "en",
        *,
        min_confidence: float = MIN_CONFIDENCE,
        max_seconds_per_phone: float = MAX_SECONDS_PER_PHONE,
    ) -> None:
        self.lang = lang
        self.min_confidence = min_confidence
        self.max_seconds_per_phone = max_seconds_per_phone
        hmm, dictionary = model_paths(lang)
        from pocketsphinx import Decoder  # type: ignore[import-untyped]

        self._decoder: Any = Decoder(
            hmm=str(hmm),
            dict=str(dictionary),
            lm=None,
            loglevel="FATAL",
            samprate=SAMPLE_RATE,
            cmn=CMN,
        )
        self._phones: Any = Decoder(
            hmm=str(hmm),
            dict=str(dictionary),
            lm=None,
            allphone=str(hmm.parent / "en-us-phone.lm.bin"),
            loglevel="FATAL",
            samprate=SAMPLE_RATE,
            cmn=CMN,
        )
        self._searches: dict[str, str] = {}
        self._lock = threading.Lock()

    def knows(self, word: str) -> bool:
        """True when the pronunciation dictionary has ``word``."""
        return self._decoder.lookup_word(word) is not None

    def _activate(self, grammar: AnswerGrammar) -> None:
        text = grammar.jsgf()
        key = hashlib.sha1(text.encode()).hexdigest()[:16]
        name = self._searches.get(key)
        if name is None:
            name = f"g{len(self._searches)}"
            self._decoder.add_jsgf_string(name, text)
            self._searches[key] = name
        self._decoder.activate_search(name)

    def _decode(self, pcm: bytes, grammar: AnswerGrammar) -> tuple[str, float]:
        with self._lock:
            self._activate(grammar)
            self._decoder.start_utt()
            self._decoder.process_raw(pcm, full_utt=True)
            self._decoder.end_utt()
            hypothesis = self._decoder.hyp()
            logmath = self._decoder.get_logmath()
        if hypothesis is None:
            return "", -1e9
        score = logmath.log(hypothesis.score) if hypothesis.score > 0 else -1e9
        return hypothesis.hypstr, float(score)

    def _phone_loop_score(self, pcm: bytes) -> tuple[float, int, int]:
        """Free phone decoding of ``pcm``: its score, frames, and phones (silence aside)."""
        with self._lock:
            phones = self._phones
            phones.start_utt()
            phones.process_raw(pcm, full_utt=True)
            phones.end_utt()
            hypothesis = phones.hyp()
            frames = int(phones.n_frames())
            logmath = phones.get_logmath()
        if hypothesis is None or hypothesis.score <= 0:
            return -1e9, max(frames, 1), 0
        heard = sum(1 for phone in hypothesis.hypstr.split() if phone != "SIL")
        return float(logmath.log(hypothesis.score)), max(frames, 1), heard

    def phone_count(self, text: str) -> int:
        """Phones of ``text`` by the pronunciation dictionary (first pronunciations)."""
        return sum(len((self._decoder.lookup_word(word) or "").split()) for word in text.split())

    def recognize(self, pcm: bytes, grammar: AnswerGrammar) -> Recognition:
        """Decode one utterance (16 kHz mono s16 PCM) against ``grammar``.

        A phrase the grammar decoder finds is kept only when (1) its score is
        close to (in practice: above) that of an unconstrained phone loop over the
        same audio: ``confidence`` = (grammar score − phone-loop score) per frame;
        speech that is none of the phrases fits the phone loop much better than
        any phrase; and (2) neither the phone loop nor the length of the speech
        says that clearly more was said than the phrase holds (a longer sentence
        forced onto a short phrase).
        """
        started = time.perf_counter()
        speech = speech_seconds(pcm)
        if speech < MIN_SPEECH_S:
            return Recognition("no_answer", speech_s=speech, seconds=time.perf_counter() - started)
        text, score = self._decode(pcm, grammar)
        value = grammar.match(text)
        confidence = 0.0
        if value is not None:
            phone_score, frames, heard = self._phone_loop_score(pcm)
            confidence = (score - phone_score) / frames
            if confidence < self.min_confidence:
                value = None
            else:
                phones = max(1, self.phone_count(text))
                if heard > MAX_PHONE_RATIO * phones or speech > self.max_seconds_per_phone * phones:
                    value = None  # clearly more was said than the phrase holds
        elapsed = time.perf_counter() - started
        if value is None:
            return Recognition(
                "not_plausible",
                text=text,
                speech_s=speech,
                seconds=elapsed,
                confidence=confidence,
            )
        return Recognition(
            "answer",
            value=value,
            text=text,
            speech_s=speech,
            seconds=elapsed,
            confidence=confidence,
        )
