"""Where rendered frames go: one PNG (the last frame), a numbered PNG pattern, or a video.

Every sink writes under a temporary name and moves the result into place on ``close()``, so a
failed render leaves no half-written file; ``close(keep=True)`` after Ctrl-C keeps what was
done (a playable video of the frames so far).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

VIDEO_SUFFIXES = (".mp4", ".gif")


def _is_pattern(path: str) -> bool:
    try:
        return path % 0 != path % 1
    except (TypeError, ValueError):
        return False


def check_output(path: str) -> str:
    """'png', 'pattern', 'mp4' or 'gif' for an output path; ValueError naming the problem."""
    p = Path(path)
    suffix = p.suffix.lower()
    if "%" in path:
        if not _is_pattern(path):
            raise ValueError(f"--output={path}: a frame pattern needs one %d-style field, "
                             "e.g. frames/smoke_%04d.png")
        if suffix != ".png":
            raise ValueError(f"--output={path}: frame patterns write .png files")
        kind = "pattern"
    elif suffix == ".png":
        kind = "png"
    elif suffix in VIDEO_SUFFIXES:
        kind = suffix[1:]
    else:
        raise ValueError(f"--output={path}: unknown suffix {suffix or '(none)'!r}; use .png, "
                         "a %d pattern ending in .png, .mp4 or .gif")
    folder = p.resolve().parent
    if not folder.is_dir():
        raise ValueError(f"--output={path}: folder {folder} does not exist")
    return kind


def _temp_name(path: Path) -> Path:
    return path.with_name(f".{path.stem}.part{path.suffix}")


class FrameSink:
    """Collects H x W x 4 uint8 frames into ``path`` (see :func:`check_output`)."""

    def __init__(self, path: str, fps: float):
        self.path = path
        self.kind = check_output(path)
        self.fps = fps
        self.count = 0
        self._last = None
        self._written: list[tuple[Path, Path]] = []  # (temporary, final)
        self._writer = None
        if self.kind in ("mp4", "gif"):
            final = Path(path)
            tmp = _temp_name(final)
            if self.kind == "mp4":
                import imageio.v2 as iio2

                # H.264 in yuv420p: the most widely playable mp4; needs even sizes (checked
                # by the CLI).
                self._writer = iio2.get_writer(
                    str(tmp), format="FFMPEG", mode="I", fps=fps, codec="libx264",
                    quality=8, macro_block_size=2, ffmpeg_log_level="error",
                    pixelformat="yuv420p")
            else:
                self._frames: list[np.ndarray] = []
            self._written.append((tmp, final))

    def add(self, frame: np.ndarray) -> None:
        rgb = np.ascontiguousarray(frame[..., :3])
        if self.kind == "png":
            self._last = rgb
        elif self.kind == "pattern":
            import imageio.v3 as iio

            final = Path(self.path % self.count)
            tmp = _temp_name(final)
            iio.imwrite(tmp, rgb)
            self._written.append((tmp, final))
        elif self.kind == "mp4":
            self._writer.append_data(rgb)
        else:
            self._frames.append(rgb)
        self.count += 1

    def close(self, keep: bool = True) -> list[Path]:
        """Finish and move the files into place (``keep``) or delete them; returns the paths."""
        import imageio.v3 as iio

        try:
            if self.kind == "mp4" and self._writer is not None:
                self._writer.close()
            elif self.kind == "gif" and keep and self._frames:
                tmp, _ = self._written[0]
                iio.imwrite(tmp, np.stack(self._frames), duration=1000.0 / self.fps, loop=0)
            elif self.kind == "png" and keep and self._last is not None:
                final = Path(self.path)
                tmp = _temp_name(final)
                iio.imwrite(tmp, self._last)
                self._written.append((tmp, final))
        finally:
            done = []
            for tmp, final in self._written:
                if keep and self.count and tmp.exists():
                    os.replace(tmp, final)
                    done.append(final)
                elif tmp.exists():
                    tmp.unlink()
        return done
