"""Folders that really refuse writes, for the output tests.

Root ignores permission bits, so as root a read-only folder is a read-only tmpfs mount and a
full disk a small tmpfs; without root a chmod'ed folder stands in for the first, and the full
disk cannot be made (its test skips). Each fixture checks that writing really fails, so a test
cannot pass on a folder that takes files after all.
"""

import contextlib
import os
import subprocess

import pytest


def _mount(path, options: str) -> None:
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")


def _unmount(path) -> None:
    subprocess.run(["umount", "-l", str(path)], capture_output=True)


@contextlib.contextmanager
def read_only(path):
    """``path`` (an empty folder) made read-only for the duration."""
    if os.geteuid() == 0:
        _mount(path, "ro,size=64k")
        cleanup = lambda: _unmount(path)  # noqa: E731
    else:
        path.chmod(0o555)
        cleanup = lambda: path.chmod(0o755)  # noqa: E731
    try:
        with pytest.raises(OSError):
            (path / "probe").write_bytes(b"x")
        yield path
    finally:
        cleanup()


@contextlib.contextmanager
def small_tmpfs(path, size: str):
    """A tmpfs of ``size`` mounted at ``path`` (root only: skips otherwise)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    _mount(path, f"size={size}")
    try:
        yield path
    finally:
        _unmount(path)


def fill(folder) -> None:
    """Fill the file system of ``folder`` to the last byte (a file named 'filler')."""
    with open(folder / "filler", "wb", buffering=0) as f:
        for chunk in (1 << 16, 1 << 12, 1):
            try:
                while True:
                    f.write(b"\0" * chunk)
            except OSError:
                pass
