"""Output files that appear whole or not at all.

Every file goes through a temporary name in its destination folder (the same file system, so
the rename is atomic): written, flushed to the disk (fsync), verified by the code that knows
its format, then renamed over the final name and the folder synced. Every failure path removes
the temporary file, and a fault becomes an OutputError naming the final path and the cause.

What can be checked before any work is checked by :func:`check_file` and :func:`check_folder`:
the folder exists, is a folder and can really be written (by creating a file there: root
ignores permission bits, not a read-only mount), the path is not a folder, some space is free.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from .errors import OutputError, ParameterError, cause_of, output_error


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def free_bytes(folder) -> int:
    """Bytes an unprivileged writer may still use on the file system of ``folder``."""
    st = os.statvfs(folder)
    return st.f_bavail * st.f_frsize


def _describe_bytes(n: int) -> str:
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{n} bytes"


def check_folder(folder, what: str, need_bytes: int = 0) -> Path:
    """``folder`` exists, is a folder, takes a new file and has ``need_bytes`` free; else
    ParameterError starting with ``what`` (e.g. ``--output=x.png``)."""
    folder = Path(folder)
    if not folder.exists():
        raise ParameterError(f"{what}: folder {folder} does not exist")
    if not folder.is_dir():
        raise ParameterError(f"{what}: {folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".pywgsmoke-probe-")
    except OSError as exc:
        raise ParameterError(f"{what}: cannot write in {folder}: {cause_of(exc)}") from None
    os.close(fd)
    os.unlink(probe)
    if need_bytes:
        free = free_bytes(folder)
        if free < need_bytes:
            raise ParameterError(
                f"{what}: no space left in {folder} ({_describe_bytes(free)} free, at least "
                f"{_describe_bytes(need_bytes)} needed)")
    return folder


def check_file(path, what: str, need_bytes: int = 0) -> Path:
    """A file may be written at ``path`` (see :func:`check_folder`); ParameterError if not."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(f"{what}: {path} is a folder")
    check_folder(path.absolute().parent, what, need_bytes)
    return path


def fsync_path(path, directory: bool = False) -> None:
    """Flush a file's (or a folder's entries') data to the disk."""
    fd = os.open(path, os.O_RDONLY | (os.O_DIRECTORY if directory else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class AtomicFile:
    """A temporary file beside ``final`` (same suffix, so writers that go by it still can),
    renamed over ``final`` by :meth:`commit`.

    Writers open ``self.path`` by name. ``finish(verify)`` syncs and verifies without renaming
    (to rename a set of files together), ``commit()`` renames, ``discard()`` removes. As a
    context manager: discarded on any exception, committed otherwise.
    """

    def __init__(self, final):
        self.final = Path(final)
        try:
            fd, name = tempfile.mkstemp(dir=self.final.absolute().parent,
                                        prefix=f".{self.final.stem}.",
                                        suffix=f".part{self.final.suffix}")
        except OSError as exc:
            raise output_error(self.final, exc) from None
        os.close(fd)
        self.path = Path(name)
        self.finished = False
        # mkstemp makes 0600 files; the result is an ordinary file for its owner's umask.
        os.chmod(self.path, 0o666 & ~_umask())

    def write(self, chunks) -> None:
        """Write ``chunks`` (bytes) into the temporary file."""
        try:
            with open(self.path, "wb") as f:
                for chunk in chunks:
                    f.write(chunk)
        except OSError as exc:
            self.discard()
            raise output_error(self.final, exc) from None

    def finish(self, verify=None) -> None:
        """fsync, then ``verify(path)`` (raises OutputError or OSError when the file is not
        complete); the temporary file is removed on any failure."""
        try:
            fsync_path(self.path)
            if verify is not None:
                verify(self.path)
        except OSError as exc:
            self.discard()
            raise output_error(self.final, exc) from None
        except BaseException:
            self.discard()
            raise
        self.finished = True

    def commit(self, verify=None) -> Path:
        """Finish (if not yet) and rename into place; returns the final path."""
        if not self.finished:
            self.finish(verify)
        try:
            os.replace(self.path, self.final)
            fsync_path(self.final.absolute().parent, directory=True)
        except OSError as exc:
            self.discard()
            raise output_error(self.final, exc) from None
        return self.final

    def discard(self) -> None:
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass  # the folder went away or turned read-only: nothing left to remove

    def __enter__(self) -> AtomicFile:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()


def write_file(final, chunks, verify=None) -> Path:
    """``chunks`` (bytes) into ``final`` through an AtomicFile; returns ``final``."""
    out = AtomicFile(final)
    out.write(chunks)
    return out.commit(verify)


def verify_size(expected: int):
    """A verify step: the file holds exactly ``expected`` bytes (nothing lost on the way)."""
    def verify(path):
        size = os.path.getsize(path)
        if size != expected:
            raise OutputError(path, f"{size} bytes on the disk, {expected} written")
    return verify


class AtomicFolder:
    """A folder whose files appear together, each whole.

    A new ``final`` is built as a temporary sibling folder and renamed into place at
    :meth:`commit`: it appears whole. Into an existing folder (a mount point, say), the files
    are written to a temporary folder inside it and moved out at :meth:`commit`, each by an
    atomic rename; files of an earlier run that the new set does not replace (``stale``) are
    removed then. :meth:`discard` removes everything written.
    """

    def __init__(self, final, what: str, stale=()):
        self.final = Path(final)
        self.what = what
        self.stale = [Path(p) for p in stale]
        self.names: list[str] = []
        self.new = not self.final.exists()
        base = self.final.absolute().parent if self.new else self.final
        if self.new:
            check_folder(base, what)
        elif not self.final.is_dir():
            raise ParameterError(f"{what}: {self.final} exists and is not a folder")
        try:
            self.path = Path(tempfile.mkdtemp(dir=base, prefix=f".{self.final.name}.",
                                              suffix=".part"))
        except OSError as exc:
            raise ParameterError(f"{what}: cannot write in {base}: {cause_of(exc)}") from None
        if self.new:
            os.chmod(self.path, 0o777 & ~_umask())

    def write(self, name: str, chunks, size: int | None = None) -> Path:
        """A file ``name`` in the folder from ``chunks`` (bytes), synced and, with ``size``,
        checked to hold exactly that many bytes; returns the path it will have."""
        path = self.path / name
        try:
            with open(path, "wb") as f:
                for chunk in chunks:
                    f.write(chunk)
            fsync_path(path)
            if size is not None:
                verify_size(size)(path)
        except OSError as exc:
            self.discard()
            raise output_error(self.final / name, exc) from None
        except BaseException:
            self.discard()
            raise
        self.names.append(name)
        return self.final / name

    def commit(self) -> list[Path]:
        """Put the files in place; returns their final paths."""
        try:
            fsync_path(self.path, directory=True)
            if self.new:
                os.rename(self.path, self.final)
            else:
                for name in self.names:
                    os.replace(self.path / name, self.final / name)
                    fsync_path(self.final, directory=True)
                keep = set(self.names)
                for old in self.stale:
                    if old.name not in keep:
                        old.unlink(missing_ok=True)
                os.rmdir(self.path)
            fsync_path(self.final.absolute().parent if self.new else self.final,
                       directory=True)
        except OSError as exc:
            self.discard()
            raise output_error(self.final, exc) from None
        return [self.final / name for name in self.names]

    def discard(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)
