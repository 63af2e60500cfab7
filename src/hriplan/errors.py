"""One exception hierarchy for everything a user can get wrong.

Every error carries where it happened (a file with line and column, or a YAML
path), the construct it was in, and a hint on how to fix it. The CLI prints
``str(error)`` and exits non-zero; a user's mistake never shows a traceback.
"""

from __future__ import annotations


class HriplanError(Exception):
    """Base class of all errors hriplan raises on purpose."""

    exit_code: int = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        context: str | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.context = context
        self.hint = hint

    @property
    def location(self) -> str:
        """``file:line:col`` (as much of it as is known), or an empty string."""
        parts: list[str] = []
        if self.file is not None:
            parts.append(self.file)
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        head = f"{self.location}: {self.message}" if self.location else self.message
        lines = [head]
        if self.context:
            lines.append(f"  in {self.context}")
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return "\n".join(lines)


class PddlError(HriplanError):
    """A PDDL file cannot be read or does not make sense."""


class PddlSyntaxError(PddlError):
    """The text is not well-formed PDDL (parentheses, tokens, sections)."""


class PddlSemanticError(PddlError):
    """Well-formed PDDL that refers to undefined names, has wrong arities or types."""


class UnsupportedFeatureError(PddlError):
    """The model uses a PDDL feature this component does not handle."""


class PlanningError(HriplanError):
    """A planner could not be run or returned something unusable."""


class PlanFormatError(HriplanError):
    """A plan file or a planner's output cannot be parsed into plan steps."""


class TaskFileError(HriplanError):
    """A task file is malformed or inconsistent; ``yaml_path`` names the field."""

    def __init__(
        self,
        message: str,
        *,
        yaml_path: str | None = None,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        context: str | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(
            message, file=file, line=line, column=column, context=context, hint=hint
        )
        self.yaml_path = yaml_path

    def __str__(self) -> str:
        text = super().__str__()
        if self.yaml_path:
            first, _, rest = text.partition("\n")
            text = f"{first} [at {self.yaml_path}]" + (f"\n{rest}" if rest else "")
        return text


class ExecutionError(HriplanError):
    """The planning-execution loop hit a condition it cannot recover from by itself."""


class RobotError(HriplanError):
    """A robot back end is missing, disconnected or sent something unusable."""


class JournalError(HriplanError):
    """A session journal is missing, truncated beyond repair or inconsistent."""
