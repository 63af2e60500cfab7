"""What may adapt for one patient, as plain data the model compiler turns into facts.

Only the *interaction* adapts, never the instrument: an ``ActAdaptation`` can change the
channel offered first, the speech rate and volume, and the listening timeout of one act;
``Adaptation.call_back_soon`` the behaviour that calls back a patient who walked away.
Items, their wording and their order are not representable here, so they cannot change.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hriplan.errors import HriplanError

#: Channels an act may offer first.
CHANNELS = ("voice", "touch")
#: Clinical limits of the adaptable settings (a clinician-reviewed range, never exceeded).
SPEECH_RATE_RANGE = (0.7, 1.0)
VOLUME_RANGE = (1.0, 1.5)
LISTEN_TIMEOUT_RANGE_S = (5.0, 30.0)


class AdaptationError(HriplanError):
    """An adaptation outside its clinical limits, or an unreadable profile."""


@dataclass(frozen=True, slots=True)
class ActAdaptation:
    """How one act is carried out for this patient, and why (``reasons``, for people)."""

    channel: str = "voice"
    speech_rate: float = 1.0
    volume: float = 1.0
    listen_timeout_s: float | None = None
    reasons: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.channel not in CHANNELS:
            raise AdaptationError(
                f"unknown channel {self.channel!r}", hint=f"use one of: {', '.join(CHANNELS)}"
            )
        _within("speech_rate", self.speech_rate, SPEECH_RATE_RANGE)
        _within("volume", self.volume, VOLUME_RANGE)
        if self.listen_timeout_s is not None:
            _within("listen_timeout_s", self.listen_timeout_s, LISTEN_TIMEOUT_RANGE_S)

    @property
    def is_default(self) -> bool:
        return (
            self.channel == "voice"
            and self.speech_rate == 1.0
            and self.volume == 1.0
            and self.listen_timeout_s is None
        )

    def behavior_args(self, act: str) -> dict[str, str]:
        """The ``adapt`` behaviour's arguments (what a robot needs to carry it out)."""
        args = {
            "act": act,
            "channel": self.channel,
            "rate": f"{self.speech_rate:g}",
            "volume": f"{self.volume:g}",
        }
        if self.listen_timeout_s is not None:
            args["timeout_s"] = f"{self.listen_timeout_s:g}"
        return args

    def to_dict(self) -> dict[str, Any]:
        return {
            "channel": self.channel,
            "speech_rate": self.speech_rate,
            "volume": self.volume,
            "listen_timeout_s": self.listen_timeout_s,
            "reasons": list(self.reasons),
        }


@dataclass(frozen=True, slots=True)
class Adaptation:
    """One session's adaptation: per act (PDDL name) settings, and the call-back behaviour."""

    acts: Mapping[str, ActAdaptation] = field(default_factory=dict)
    call_back_soon: bool = False
    call_back_reason: str = ""

    @property
    def is_empty(self) -> bool:
        return not self.call_back_soon and all(a.is_default for a in self.acts.values())

    def to_dict(self) -> dict[str, Any]:
        return {
            "acts": {name: a.to_dict() for name, a in sorted(self.acts.items())},
            "call_back_soon": self.call_back_soon,
            "call_back_reason": self.call_back_reason,
        }

    @staticmethod
    def from_dict(data: Mapping[str, Any], source: str = "adaptation") -> Adaptation:
        """The adaptation ``to_dict`` wrote (a journal's header): what a replay compiles."""
        try:
            acts = {
                str(name): ActAdaptation(
                    channel=str(act.get("channel", "voice")),
                    speech_rate=float(act.get("speech_rate", 1.0)),
                    volume=float(act.get("volume", 1.0)),
                    listen_timeout_s=(
                        None if act.get("listen_timeout_s") is None
                        else float(act["listen_timeout_s"])
                    ),
                    reasons=tuple(str(r) for r in act.get("reasons") or ()),
                )
                for name, act in dict(data.get("acts") or {}).items()
            }
            return Adaptation(
                acts=acts,
                call_back_soon=bool(data.get("call_back_soon", False)),
                call_back_reason=str(data.get("call_back_reason", "")),
            )
        except (TypeError, ValueError, AttributeError) as error:
            raise AdaptationError(
                f"{source}: not an adaptation ({type(error).__name__}: {error})",
                hint="it is written by Adaptation.to_dict",
            ) from None

    def summary(self) -> list[str]:
        """One line per change, with its reason (what the console shows)."""
        lines = []
        for name, act in sorted(self.acts.items()):
            if act.is_default:
                continue
            parts = []
            if act.channel != "voice":
                parts.append(f"{act.channel} first")
            if act.speech_rate != 1.0 or act.volume != 1.0:
                parts.append(f"speech rate {act.speech_rate:g}, volume {act.volume:g}")
            if act.listen_timeout_s is not None:
                parts.append(f"listen {act.listen_timeout_s:g} s")
            lines.append(f"{name}: {'; '.join(parts)} ({'; '.join(act.reasons)})")
        if self.call_back_soon:
            lines.append(f"call the patient back at once ({self.call_back_reason})")
        return lines


def _within(name: str, value: float, bounds: tuple[float, float]) -> None:
    low, high = bounds
    if not low <= value <= high:
        raise AdaptationError(
            f"{name} {value:g} is outside its clinical limits [{low:g}, {high:g}]",
            hint="adaptations never leave the clinician-reviewed range",
        )
