"""The errors a user can cause, as opposed to bugs.

The command line prints these as one line (and exits 2 for a bad value, 1 for an output that
could not be written); any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import errno as _errno
import os


class ParameterError(ValueError):
    """A value the user gave (an option, a scene file key, a parameter, an array) is unusable.

    The message names the value and what is allowed. A ValueError, so code that caught the
    ValueErrors of earlier versions still does. ``owner`` (a parameter class), ``field`` (its
    field's name) and ``reason`` (what is wrong with the value, without it) say which parameter
    it is, where it is one: the scene file and the command line name it by its own key and the
    value as the user wrote it.
    """

    def __init__(self, message: str, *, owner: type | None = None, field: str | None = None,
                 reason: str | None = None):
        super().__init__(message)
        self.owner = owner
        self.field = field
        self.reason = reason


class OutputError(OSError):
    """A file or folder could not be written; ``str()`` names the path and the cause."""

    def __init__(self, path, cause: str, errno: int | None = None):
        super().__init__(errno, cause)
        self.path = str(path)
        self.cause = cause

    def __str__(self) -> str:
        return f"cannot write {self.path}: {self.cause}"


#: errno -> the cause as a user reads it (the rest: os.strerror in lower case).
_CAUSES = {
    _errno.ENOSPC: "no space left on the device",
    _errno.EDQUOT: "disk quota exceeded",
    _errno.EROFS: "read-only file system",
    _errno.EACCES: "permission denied",
    _errno.EPERM: "permission denied",
    _errno.EISDIR: "is a folder",
    _errno.ENOTDIR: "a part of the path is not a folder",
    _errno.ENOENT: "the folder does not exist",
    _errno.EIO: "input/output error",
    _errno.EFBIG: "file too large for the file system",
    _errno.ENAMETOOLONG: "file name too long",
}


def cause_of(exc: OSError) -> str:
    """A short, lower-case cause for an OSError ("no space left on the device", ...)."""
    if exc.errno in _CAUSES:
        return _CAUSES[exc.errno]
    if exc.errno:
        return os.strerror(exc.errno).lower()
    return str(exc) or type(exc).__name__


def output_error(path, exc: OSError) -> OutputError:
    """An OutputError for ``path`` from the OSError that stopped writing it."""
    if isinstance(exc, OutputError):
        return exc
    return OutputError(path, cause_of(exc), exc.errno)
