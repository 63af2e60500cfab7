"""Text to speech with espeak-ng: WAV for a speaker, 16 kHz PCM for the recogniser.

espeak-ng (``apt-get install espeak-ng``) has voices for every session language
we ship (``en``, ``es``); ``sox`` (``apt-get install sox``) resamples its
22.05 kHz output to the 16 kHz mono 16-bit PCM that pocketsphinx models expect.
"""

from __future__ import annotations

import functools
import io
import shutil
import subprocess
import wave
from collections.abc import Mapping
from dataclasses import dataclass

from hriplan.errors import RobotError

#: espeak-ng voice per session language.
VOICES: Mapping[str, str] = {"en": "en-us", "es": "es", "fr": "fr", "de": "de"}

#: Sample rate the recogniser works at.
SAMPLE_RATE = 16000


def require_tool(name: str, package: str) -> str:
    """The path of a command-line tool, or a ``RobotError`` saying how to install it."""
    path = shutil.which(name)
    if path is None:
        raise RobotError(
            f"{name} is not installed",
            hint=f"apt-get install {package} (the voice back end needs it)",
        )
    return path


@dataclass(frozen=True, slots=True)
class Speaker:
    """espeak-ng with one voice per language; ``voice`` overrides it (``en-gb``, ``en-us+f3``…)."""

    voice: str | None = None
    words_per_minute: int = 150

    def voice_for(self, lang: str) -> str:
        if self.voice is not None:
            return self.voice
        voice = VOICES.get(lang)
        if voice is None:
            raise RobotError(
                f"no espeak-ng voice configured for language {lang!r}",
                hint=f"known: {', '.join(sorted(VOICES))}",
            )
        return voice

    def wav(self, text: str, lang: str = "en") -> bytes:
        """``text`` spoken in ``lang``, as a WAV file's bytes (espeak-ng's own rate)."""
        espeak = require_tool("espeak-ng", "espeak-ng")
        result = subprocess.run(
            [
                espeak,
                "-v",
                self.voice_for(lang),
                "-s",
                str(self.words_per_minute),
                "--stdout",
                text,
            ],
            capture_output=True,
            check=False,
        )
        if result.returncode != 0 or not result.stdout:
            raise RobotError(
                f"espeak-ng failed: {result.stderr.decode(errors='replace').strip()[:200]}",
                hint=f"check `espeak-ng -v {self.voice_for(lang)} test`",
            )
        return result.stdout

    def pcm(self, text: str, lang: str = "en", *, pad_s: float = 0.3) -> bytes:
        """``text`` as 16 kHz mono signed 16-bit PCM with ``pad_s`` of silence each side."""
        return wav_to_pcm(self.wav(text, lang), pad_s=pad_s)


@functools.lru_cache(maxsize=512)
def _espeak(espeak: str, voice: str, words_per_minute: int, text: str) -> bytes:
    """espeak-ng's WAV for ``text`` (cached: sessions repeat "Thank you." a lot)."""
    result = subprocess.run(
        [espeak, "-v", voice, "-s", str(words_per_minute), "--stdout", text],
        capture_output=True,
        check=False,
    )
    if result.returncode != 0 or not result.stdout:
        raise RobotError(
            f"espeak-ng failed: {result.stderr.decode(errors='replace').strip()[:200]}",
            hint=f"check `espeak-ng -v {voice} test`",
        )
    return result.stdout


def wav_to_pcm(wav_bytes: bytes, *, pad_s: float = 0.0) -> bytes:
    """Any WAV → 16 kHz mono s16 PCM (through sox), with optional silence padding."""
    sox = require_tool("sox", "sox")
    command = [
        sox,
        "-R",  # repeatable dither: the same text gives the same samples
        "-V1",
        "-t",
        "wav",
        "-",
        "-t",
        "raw",
        "-r",
        str(SAMPLE_RATE),
        "-c",
        "1",
        "-b",
        "16",
        "-e",
        "signed-integer",
        "-",
    ]
    if pad_s > 0:
        command += ["pad", f"{pad_s:g}", f"{pad_s:g}"]
    result = subprocess.run(command, input=wav_bytes, capture_output=True, check=False)
    if result.returncode != 0:
        raise RobotError(f"sox failed: {result.stderr.decode(errors='replace').strip()[:200]}")
    return result.stdout


def pcm_to_wav(pcm: bytes, sample_rate: int = SAMPLE_RATE) -> bytes:
    """16-bit mono PCM → WAV bytes."""
    buffer = io.BytesIO()
    with wave.open(buffer, "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(sample_rate)
        out.writeframes(pcm)
    return buffer.getvalue()


def read_wav_pcm(wav_bytes: bytes) -> bytes:
    """PCM at 16 kHz mono from a WAV: as is when it already is, through sox otherwise."""
    with wave.open(io.BytesIO(wav_bytes)) as source:
        if (source.getframerate(), source.getnchannels(), source.getsampwidth()) == (
            SAMPLE_RATE,
            1,
            2,
        ):
            return bytes(source.readframes(source.getnframes()))
    return wav_to_pcm(wav_bytes)
