"""Per-act speech grammars: every phrase the patient may say, mapped to the answer it means.

A grammar is built from an act's answer options (their texts and spoken
synonyms) or from its answer type (``yesno``, ``number``, ``year``,
``weekday``, ``month``), then written as JSGF for pocketsphinx. A phrase that
would mean two different options is dropped (it could not be scored), and so
is any phrase with a word the recogniser's dictionary does not know.

Single-word synonyms of closed options are left out of the speech grammar on
purpose: a grammar forces every sound onto *some* phrase, and one-word phrases
are what short off-topic speech ("hello", "purple") lands on. Whole option
texts are long enough to tell apart from everything else.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from hriplan.robots.base import Option

_ONES = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
]
_TENS = ["_", "_", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]

WEEKDAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")
MONTHS = [
    "january",
    "february",
    "march",
    "april",
    "may",
    "june",
    "july",
    "august",
    "september",
    "october",
    "november",
    "december",
]

#: Synonyms of closed options shorter than this are left out of speech grammars.
MIN_SYNONYM_WORDS = 3

YES_PHRASES = ("yes", "yes it is", "yes please", "that is right", "correct", "yeah")
NO_PHRASES = ("no", "no it is not", "that is wrong", "not really", "nope")


def normalize(text: str) -> str:
    """Lower-case words, digits spelled out, no punctuation: ``"I'm 84!"`` → ``i'm eighty four``."""
    spaced = re.sub(r"\d+", lambda m: f" {number_words(int(m.group()))} ", text.lower())
    return " ".join(re.sub(r"[^a-z' ]", " ", spaced.replace("-", " ")).split())


def number_words(number: int) -> str:
    """English words for 0 ≤ number < 10000 (``84`` → ``eighty four``)."""
    if number < 0 or number >= 10000:
        raise ValueError(f"{number} is out of range")
    if number < 20:
        return _ONES[number]
    if number < 100:
        tens, ones = divmod(number, 10)
        return _TENS[tens] + (f" {_ONES[ones]}" if ones else "")
    if number < 1000:
        hundreds, rest = divmod(number, 100)
        return f"{_ONES[hundreds]} hundred" + (f" and {number_words(rest)}" if rest else "")
    thousands, rest = divmod(number, 1000)
    words = f"{_ONES[thousands]} thousand"
    if rest:
        words += f" and {number_words(rest)}" if rest < 100 else f" {number_words(rest)}"
    return words


def year_phrases(year: int) -> set[str]:
    """Ways to say a year (``nineteen eighty four``, ``two thousand and four``…)."""
    phrases = {number_words(year), number_words(year).replace(" and ", " ")}
    century, rest = divmod(year, 100)
    if rest == 0:
        phrases.add(f"{number_words(century)} hundred")
    elif rest < 10:
        phrases.add(f"{number_words(century)} oh {number_words(rest)}")
    else:
        phrases.add(f"{number_words(century)} {number_words(rest)}")
    return phrases


@dataclass(frozen=True, slots=True)
class AnswerGrammar:
    """Phrase → answer value, plus what was dropped and why (for the session log)."""

    name: str
    phrases: Mapping[str, str]
    exact_only: bool = False
    dropped: tuple[str, ...] = field(default_factory=tuple)

    def jsgf(self) -> str:
        """The grammar in JSGF (one public rule of alternatives)."""
        if not self.phrases:
            raise ValueError(f"grammar {self.name} has no phrases")
        alternatives = " | ".join(f"( {phrase} )" for phrase in sorted(self.phrases))
        rule = re.sub(r"\W", "_", self.name) or "answer"
        return f"#JSGF V1.0;\ngrammar {rule};\npublic <answer> = {alternatives} ;\n"

    def match(self, hypothesis: str, *, min_coverage: float = 0.8) -> str | None:
        """The value ``hypothesis`` stands for, or ``None`` (not an answer).

        An exact phrase matches. A recogniser may also stop a few phones short of
        a long phrase's end; a hypothesis that is the start of exactly one value's
        phrases and covers at least ``min_coverage`` of its words (and at least
        three words) matches that value too. Never for numbers or years, whose
        prefixes are other numbers.
        """
        text = normalize(hypothesis)
        if not text:
            return None
        if text in self.phrases:
            return self.phrases[text]
        if self.exact_only:
            return None
        words = text.split()
        values = {
            value
            for phrase, value in self.phrases.items()
            if phrase.split()[: len(words)] == words
            and len(words) >= 3
            and len(words) >= min_coverage * len(phrase.split())
        }
        return values.pop() if len(values) == 1 else None


def build_grammar(
    name: str,
    entries: Iterable[tuple[str, str]],
    *,
    known_word: Callable[[str], bool] = lambda _word: True,
    exact_only: bool = False,
) -> AnswerGrammar:
    """A grammar from (phrase, value) pairs; ambiguous and unpronounceable phrases dropped."""
    values: dict[str, set[str]] = {}
    for phrase, value in entries:
        text = normalize(phrase)
        if text:
            values.setdefault(text, set()).add(value)
    phrases: dict[str, str] = {}
    dropped: list[str] = []
    for text, meaning in values.items():
        if len(meaning) > 1:
            dropped.append(f"{text!r} means {' and '.join(sorted(meaning))}")
        elif not all(known_word(word) for word in text.split()):
            unknown = [w for w in text.split() if not known_word(w)]
            dropped.append(f"{text!r}: unknown word(s) {', '.join(unknown)}")
        else:
            phrases[text] = next(iter(meaning))
    return AnswerGrammar(name, phrases, exact_only, tuple(dropped))


def grammar_for(
    name: str,
    answer_type: str,
    options: Sequence[Option] = (),
    *,
    synonyms: Mapping[str, Sequence[str]] | None = None,
    number_range: tuple[int, int] = (0, 100),
    year_range: tuple[int, int] = (1900, 2039),
    known_word: Callable[[str], bool] = lambda _word: True,
) -> AnswerGrammar:
    """The grammar of an act: its options (with multi-word ``synonyms`` per option
    value) when it has any, else the phrases of its ``answer_type``."""
    kind = answer_type.lower().replace("-", "_")
    entries: list[tuple[str, str]] = []
    if kind in {"yesno", "yes_no", "confirmation", "boolean"}:
        entries += [(p, "yes") for p in YES_PHRASES] + [(p, "no") for p in NO_PHRASES]
        return build_grammar(name, entries, known_word=known_word, exact_only=True)
    if options:
        for option in options:
            entries.append((option.text, option.value))
            spoken_value = option.value.replace("_", " ")
            if len(spoken_value.split()) >= MIN_SYNONYM_WORDS:
                entries.append((spoken_value, option.value))
            for synonym in (synonyms or {}).get(option.value, ()):
                if len(normalize(synonym).split()) >= MIN_SYNONYM_WORDS:
                    entries.append((synonym, option.value))
        return build_grammar(name, entries, known_word=known_word)
    if kind in {"number", "integer", "count", "age"}:
        low, high = number_range
        for number in range(low, high + 1):
            entries.append((number_words(number), str(number)))
            entries.append((number_words(number).replace(" and ", " "), str(number)))
        return build_grammar(name, entries, known_word=known_word, exact_only=True)
    if kind == "year":
        low, high = year_range
        for year in range(low, high + 1):
            entries += [(phrase, str(year)) for phrase in year_phrases(year)]
        return build_grammar(name, entries, known_word=known_word, exact_only=True)
    if kind in {"weekday", "day_of_week"}:
        entries += [(day, day) for day in WEEKDAYS]
        return build_grammar(name, entries, known_word=known_word, exact_only=True)
    if kind == "month":
        entries += [(month, month) for month in MONTHS]
        return build_grammar(name, entries, known_word=known_word, exact_only=True)
    raise ValueError(f"no speech grammar for answer type {answer_type!r} without options")
