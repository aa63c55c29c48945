"""Where rendered frames go: one PNG (the last frame), a numbered PNG pattern, or a video.

Every file is written through :class:`pywgsmoke.outputs.AtomicFile`: under a temporary name
in its folder, synced, verified (a PNG's chunks read back, a GIF's frames counted, an mp4's
ffmpeg exit status checked and its frames counted back from the finished container), then
renamed. ``close(keep=True)`` after an interrupt keeps what was done (a playable video of the
frames so far); any failure removes the temporary files and raises OutputError naming the
final path and the cause.
"""

from __future__ import annotations

import collections
import subprocess
import threading
from fractions import Fraction
from pathlib import Path

import numpy as np

from .errors import OutputError, ParameterError, cause_of, output_error
from .outputs import AtomicFile, check_file

VIDEO_SUFFIXES = (".mp4", ".gif")

#: x264's constant rate factor: 10 is visually lossless smoke (what imageio's quality=8 gave).
MP4_CRF = 10


def _is_pattern(path: str) -> bool:
    try:
        return path % 0 != path % 1
    except (TypeError, ValueError):
        return False


def output_kind(path: str) -> str:
    """'png', 'pattern', 'mp4' or 'gif' for an output path, from its name alone."""
    suffix = Path(path).suffix.lower()
    if "%" in path:
        if not _is_pattern(path):
            raise ParameterError(f"--output={path}: a frame pattern needs one %d-style field, "
                                 "e.g. frames/smoke_%04d.png")
        if suffix != ".png":
            raise ParameterError(f"--output={path}: frame patterns write .png files")
        return "pattern"
    if suffix == ".png":
        return "png"
    if suffix in VIDEO_SUFFIXES:
        return suffix[1:]
    raise ParameterError(f"--output={path}: unknown suffix {suffix or '(none)'!r}; use .png, "
                         "a %d pattern ending in .png, .mp4 or .gif")


def check_output(path: str, need_bytes: int = 0) -> str:
    """The kind of ``path`` (see :func:`output_kind`) after checking that it can be written:
    its folder exists and takes files, it is not a folder, ``need_bytes`` are free.
    ParameterError naming the problem otherwise."""
    kind = output_kind(path)
    check_file(path % 0 if kind == "pattern" else path, f"--output={path}", need_bytes)
    return kind


def matte_path(path: str) -> str:
    """Where a frame's matte goes: ``NAME_matte.png`` beside ``NAME.png`` (a pattern's
    ``%d`` field kept)."""
    p = Path(path)
    return str(p.with_name(f"{p.stem}_matte{p.suffix}"))


def matte_image(coverage: np.ndarray) -> np.ndarray:
    """A coverage (H x W, 0 to 1) as the 16-bit grey a matte PNG holds: 0 clear, 65535
    opaque."""
    return np.round(np.clip(coverage, 0.0, 1.0) * 65535.0).astype(np.uint16)


def frame_bytes(width: int, height: int) -> int:
    """Room for one frame of any kind (uncompressed RGB and headers), bytes."""
    return width * height * 3 + 64 * 1024


# --------------------------------------------------------------------------------------------
# Verification: each raises OutputError when the file is not what was written.


def _verify_image(final, size, frames: int | None = None):
    def verify(path):
        from PIL import Image

        try:
            with Image.open(path) as im:
                got, n = im.size, getattr(im, "n_frames", 1)
                if frames is None:
                    im.verify()  # every chunk's CRC, to the end of the file
        except (OSError, SyntaxError, EOFError, ValueError) as exc:
            raise OutputError(final, f"the written file does not read back ({exc})") from None
        if tuple(got) != tuple(size) or (frames is not None and n != frames):
            raise OutputError(final, f"read back {n} frames of {got[0]}x{got[1]}, wrote "
                              f"{frames or 1} of {size[0]}x{size[1]}")
    return verify


def _ffmpeg_cause(lines) -> tuple[str, int | None]:
    import errno

    text = " ".join(lines)
    for needle, code in (("No space left", errno.ENOSPC), ("Read-only file system", errno.EROFS),
                         ("Input/output error", errno.EIO), ("Disk quota", errno.EDQUOT),
                         ("Permission denied", errno.EACCES)):
        if needle in text:
            return cause_of(OSError(code, "")), code
    return "", None


def _save_image(out: AtomicFile, frames, **options) -> None:
    """One PNG, or an animated GIF of several frames, into ``out``'s temporary file."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]  # uint16 H x W: 16-bit grey
    extra = {"save_all": True, "append_images": images[1:]} if len(images) > 1 else {}
    try:
        images[0].save(out.path, format=out.final.suffix[1:].upper(), **extra, **options)
    except OSError as exc:
        out.discard()
        raise output_error(out.final, exc) from None


class _Mp4:
    """H.264 in yuv420p through a pipe to ffmpeg (imageio-ffmpeg's binary), whose exit status
    is checked; its own session keeps a terminal's Ctrl-C from killing it mid-file."""

    def __init__(self, out: AtomicFile, fps: float, width: int, height: int):
        import imageio_ffmpeg

        self.out = out
        self.frames = 0
        self.shape = (height, width, 3)
        rate = str(Fraction(fps).limit_denominator(1000))
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-nostdin",
               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", rate,
               "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p",
               "-crf", str(MP4_CRF), str(out.path)]
        try:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.PIPE, start_new_session=True)
        except OSError as exc:
            out.discard()
            raise OutputError(out.final, f"cannot start ffmpeg: {exc}") from None
        self.errors: collections.deque[str] = collections.deque(maxlen=20)
        self._reader = threading.Thread(target=self._read_errors, daemon=True)
        self._reader.start()

    def _read_errors(self) -> None:
        for line in self.proc.stderr:
            self.errors.append(line.decode(errors="replace").strip())

    def _failure(self, status) -> OutputError:
        self._reader.join(timeout=5)
        cause, code = _ffmpeg_cause(self.errors)
        if not cause:
            last = next((e for e in reversed(self.errors) if e), "no message")
            cause = f"ffmpeg failed (exit status {status}): {last}"
        return OutputError(self.out.final, cause, code)

    def append(self, rgb: np.ndarray) -> None:
        if rgb.shape != self.shape:
            raise ValueError(f"frame of shape {rgb.shape}, the video is {self.shape}")
        try:
            self.proc.stdin.write(rgb.tobytes())
        except OSError:
            # ffmpeg stopped (a full disk, say): its status and messages tell why.
            raise self._failure(self.proc.wait()) from None
        self.frames += 1

    def finish(self) -> None:
        """Let ffmpeg finish the container, check its status, then count the frames back."""
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        status = self.proc.wait()
        self._reader.join(timeout=5)
        if status != 0:
            raise self._failure(status)
        self.out.finish(self._verify)

    def _verify(self, path) -> None:
        import imageio_ffmpeg

        # -c copy demuxes every packet without decoding: fast, and it fails on a container
        # that was never finished (no moov atom).
        r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-nostdin",
                            "-i", str(path), "-map", "0:v:0", "-c", "copy", "-f", "null",
                            "-progress", "pipe:1", "-nostats", "-"],
                           capture_output=True, text=True, start_new_session=True)
        counts = [int(v) for k, _, v in (ln.partition("=") for ln in r.stdout.splitlines())
                  if k == "frame" and v.strip().isdigit()]
        got = counts[-1] if counts else 0
        if r.returncode != 0 or got != self.frames:
            why = (r.stderr.strip().splitlines() or [""])[-1]
            raise OutputError(self.out.final, f"the finished video holds {got} of "
                              f"{self.frames} frames {why}".strip())

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.out.discard()


class FrameSink:
    """Collects H x W x 4 uint8 frames into ``path`` (see :func:`check_output`); with
    ``matte``, each PNG frame's smoke coverage (H x W, 0 to 1) beside it as a 16-bit grey
    ``NAME_matte.png`` (:func:`matte_path`), finished and moved into place with its frame."""

    def __init__(self, path: str, fps: float, matte: bool = False):
        self.path = path
        self.kind = check_output(path)
        if matte and self.kind not in ("png", "pattern"):
            raise ParameterError(f"--output={path}: --matte writes a PNG matte beside each PNG "
                                 "frame; give file.png or a frames_%04d.png pattern")
        self.matte = matte
        self._last_matte: np.ndarray | None = None
        self.fps = fps
        self.count = 0
        self._last: np.ndarray | None = None
        self._frames: list[np.ndarray] = []  # gif
        self._pending: list[AtomicFile] = []  # pattern frames, renamed together by close()
        self._mp4: _Mp4 | None = None

    def add(self, frame: np.ndarray, coverage: np.ndarray | None = None) -> None:
        """One frame; its smoke ``coverage`` where the sink writes mattes."""
        rgb = np.ascontiguousarray(frame[..., :3])
        if self.matte and (coverage is None or coverage.shape != rgb.shape[:2]):
            raise ValueError("a sink writing mattes needs each frame's coverage at its size")
        first = len(self._pending)  # this frame's files (its matte's too) start here
        try:
            if self.kind == "png":
                self._last = rgb
                self._last_matte = matte_image(coverage) if self.matte else None
            elif self.kind == "pattern":
                images = [(self.path % self.count, rgb)]
                if self.matte:
                    images.append((matte_path(self.path) % self.count, matte_image(coverage)))
                for name, image in images:
                    out = AtomicFile(name)
                    self._pending.append(out)
                    _save_image(out, [image])
                    out.finish(_verify_image(out.final, (rgb.shape[1], rgb.shape[0])))
            elif self.kind == "mp4":
                if self._mp4 is None:
                    self._mp4 = _Mp4(AtomicFile(self.path), self.fps, rgb.shape[1],
                                     rgb.shape[0])
                self._mp4.append(rgb)
            else:
                self._frames.append(rgb)
        except Exception:
            # An output that failed once (a full disk) is not finished later.
            self.discard()
            raise
        except BaseException:
            if self.kind == "pattern" and any(not o.finished for o in self._pending[first:]):
                for out in self._pending[first:]:  # only the frame in progress, matte and all
                    out.discard()
                del self._pending[first:]
            raise
        self.count += 1

    def close(self, keep: bool = True) -> list[Path]:
        """Finish and move the files into place (``keep``) or delete them; returns the paths.
        Nothing is kept without a frame."""
        try:
            if not (keep and self.count):
                self.discard()
                return []
            if self.kind == "png":
                h, w = self._last.shape[:2]
                images = [(self.path, self._last)]
                if self._last_matte is not None:
                    images.append((matte_path(self.path), self._last_matte))
                outs = []
                for name, image in images:
                    out = AtomicFile(name)
                    self._pending.append(out)
                    _save_image(out, [image])
                    out.finish(_verify_image(out.final, (w, h)))
                    outs.append(out)
                done = [out.commit() for out in outs]
                self._pending = []
                return done
            if self.kind == "pattern":
                done = [out.commit() for out in self._pending]
                self._pending = []
                return done
            if self.kind == "mp4":
                self._mp4.finish()
                done = [self._mp4.out.commit()]
                self._mp4 = None
                return done
            return [self._write_gif()]
        except BaseException:
            self.discard()
            raise

    def _write_gif(self) -> Path:
        out = AtomicFile(self.path)
        _save_image(out, self._frames, duration=1000.0 / self.fps, loop=0)
        h, w = self._frames[0].shape[:2]
        return out.commit(_verify_image(out.final, (w, h), frames=len(self._frames)))

    def discard(self) -> None:
        """Remove every temporary file (nothing under a final name is touched)."""
        for out in self._pending:
            out.discard()
        self._pending = []
        if self._mp4 is not None:
            self._mp4.kill()
            self._mp4 = None
