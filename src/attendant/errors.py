"""Typed exceptions shared by all stages.

Every user-facing failure derives from :class:`AttendantError`; the command line
prints its message and exits with status 2, never a traceback. Stages define their
own subclasses (``PerceptionError``, ``PlanningError`` ...) next to their code.
"""

from __future__ import annotations


class AttendantError(Exception):
    """Base class of every error this package raises on purpose."""


class InputFileError(AttendantError):
    """A file given by the user is missing, unreadable or malformed.

    The message always names the file and, where one is at fault, the field.
    """

    def __init__(self, path: object, message: str, field: str | None = None) -> None:
        self.path = str(path)
        self.field = field
        where = f"{self.path}: field '{field}'" if field else self.path
        super().__init__(f"{where}: {message}")


def one_line(exc: BaseException) -> str:
    """An exception's message on one line; a YAML syntax error as ``line L, column C: problem``."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if mark is not None and problem:
        context = getattr(exc, "context", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}"
        return f"{where}: {problem}" + (f" ({context})" if context else "")
    return " ".join(str(exc).split())
