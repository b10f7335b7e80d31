"""Typed exceptions shared by all stages, and the helpers that keep their messages short.

Every user-facing failure derives from :class:`AttendantError`; the command line
prints its message and exits with status 2, never a traceback. Stages define their
own subclasses (``PerceptionError``, ``PlanningError`` ...) next to their code.
"""

from __future__ import annotations

QUOTE_CHARS = 80
"""The most characters of an offending value (or field name) that an error message shows."""


class AttendantError(Exception):
    """Base class of every error this package raises on purpose."""


class InputFileError(AttendantError):
    """A file given by the user is missing, unreadable or malformed.

    The message always names the file and, where one is at fault, the field (shown
    cut to :data:`QUOTE_CHARS` characters; :attr:`field` keeps it whole). It is one
    line: line breaks and other unprintable characters (from a key or a file name in
    the file) are shown escaped.
    """

    def __init__(self, path: object, message: str, field: str | None = None) -> None:
        self.path = str(path)
        self.field = field
        where = f"{self.path}: field '{shorten(field)}'" if field else self.path
        super().__init__(printable(f"{where}: {message}"))


def printable(text: str) -> str:
    """``text`` with line breaks and other unprintable characters escaped as in ``repr`` (``\\n``)."""
    return text if text.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def shorten(text: str, limit: int = QUOTE_CHARS) -> str:
    """``text`` cut to at most ``limit`` characters, the cut marked by a trailing ``...``."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def shorten_path(path: object, limit: int = QUOTE_CHARS) -> str:
    """A path for an error message, at most ``limit`` characters: its end, where the name is (``.../m.pgm``)."""
    text = str(path)
    return text if len(text) <= limit else "..." + text[len(text) - limit + 3 :]


def quote(value: object) -> str:
    """``repr(value)`` for an error message, at most :data:`QUOTE_CHARS` characters."""
    try:
        text = repr(value)
    except ValueError:  # an integer past Python's digit limit for str()
        text = f"<{type(value).__name__} too large to show>"
    return shorten(text)


def one_line(exc: BaseException) -> str:
    """An exception's message on one line; a YAML syntax error as ``line L, column C: problem``."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if mark is not None and problem:
        context = getattr(exc, "context", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}"
        return f"{where}: {problem}" + (f" ({context})" if context else "")
    return " ".join(str(exc).split())


def os_error_text(exc: OSError) -> str:
    """An operating-system error on one line naming its path(s): ``/dev/null/x: Not a directory``."""
    reason = exc.strerror or one_line(exc)
    if exc.filename is None:
        return reason
    paths = f"{exc.filename}" if exc.filename2 is None else f"{exc.filename} -> {exc.filename2}"
    return f"{paths}: {reason}"
