"""Warnings the PDDL reader gives where it accepts sloppy input (IPC files often are)."""

from __future__ import annotations


class PddlWarning(UserWarning):
    """A construct that was accepted leniently; carries where it is in the file."""

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        context: str | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.context = context
        super().__init__(str(self))

    @property
    def location(self) -> str:
        """``file:line:col`` (as much of it as is known)."""
        parts = [self.file or "<string>"]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        text = f"{self.location}: {self.message}"
        if self.context:
            text += f" (in {self.context})"
        return text
