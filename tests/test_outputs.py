"""Render outputs: a final name only for a complete, verified file; every fault one line.

Faults are injected at chosen points (the writer, fsync, the rename, a file that reads back
short, ffmpeg failing mid-video or at its trailer or finishing without a container), then
made real: a read-only mount, a full tmpfs, a folder where the file should go, and signals
sent to a rendering subprocess.
"""

import errno
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from mounts import fill, read_only, small_tmpfs
from test_cli import run_cli_here

from pywgsmoke import outputs
from pywgsmoke.errors import OutputError, ParameterError
from pywgsmoke.video import FrameSink

imageio = pytest.importorskip("imageio.v2")

KINDS = {"png": "x.png", "pattern": "x_%02d.png", "mp4": "x.mp4", "gif": "x.gif"}
CAUSES = {errno.ENOSPC: "no space left on the device", errno.EIO: "input/output error"}
SMALL = ("--size", "64x48", "--quiet")


def frames(n=4, shape=(48, 64)):
    rng = np.random.default_rng(3)
    return [rng.integers(0, 255, (*shape, 4), dtype=np.uint8) for _ in range(n)]


def render_into(folder, name, n=4):
    sink = FrameSink(str(folder / name), 30.0)
    for f in frames(n):
        sink.add(f)
    return sink.close(keep=True)


def left_over(folder, before=()):
    return sorted(p.name for p in folder.iterdir() if p.name not in before)


def test_every_kind_writes_and_verifies(tmp_path):
    for kind, name in KINDS.items():
        written = render_into(tmp_path, name)
        assert len(written) == (4 if kind == "pattern" else 1)
    assert left_over(tmp_path) == ["x.gif", "x.mp4", "x.png", "x_00.png", "x_01.png",
                                   "x_02.png", "x_03.png"]
    assert imageio.get_reader(tmp_path / "x.mp4").count_frames() == 4
    assert len(imageio.mimread(tmp_path / "x.gif")) == 4
    assert oct(os.stat(tmp_path / "x.png").st_mode & 0o777) != oct(0o600)  # not mkstemp's


# --------------------------------------------------------------------------------------------
# Injected faults


def _failing_save(code, after_bytes=100):
    """PIL's save that writes the start of the file, then fails like a full disk."""
    from PIL import Image

    real = Image.Image.save

    def save(self, fp, *args, **kwargs):
        import io

        buffer = io.BytesIO()
        real(self, buffer, *args, **kwargs)
        with open(fp, "wb") as f:
            f.write(buffer.getvalue()[:after_bytes])
        raise OSError(code, os.strerror(code))
    return save


def _nth(calls, n, code, real, failing=None):
    """``real``, but the ``n``-th call raises OSError(code) (or runs ``failing``)."""
    def fake(*args, **kwargs):
        calls.append(1)
        if len(calls) == n:
            if failing is not None:
                return failing(*args, **kwargs)
            raise OSError(code, os.strerror(code))
        return real(*args, **kwargs)
    return fake


def _truncate_then_sync(path_fd_sync):
    def fake(fd):
        os.truncate(f"/proc/self/fd/{fd}", 10)  # the disk kept 10 bytes of it
        return path_fd_sync(fd)
    return fake


#: (point, errno): the writer, fsync and the rename fail with either; "short": the disk
#: kept only the start of the file and nothing said so, which only reading it back finds.
POINTS = [(p, c) for p in ("write", "fsync", "rename") for c in (errno.ENOSPC, errno.EIO)]
POINTS.append(("short", None))


@pytest.mark.parametrize("point,code", POINTS, ids=[f"{p}-{errno.errorcode.get(c, '')}"
                                                    for p, c in POINTS])
@pytest.mark.parametrize("kind", ["png", "pattern", "gif"])
def test_image_faults_leave_nothing_but_the_old_file(tmp_path, monkeypatch, kind, point, code):
    name = KINDS[kind]
    final = tmp_path / (name % 2 if kind == "pattern" else name)
    final.write_bytes(b"an earlier render")
    nth = 3 if kind == "pattern" else 1  # a pattern fails at its third frame
    if point == "write":
        from PIL import Image

        monkeypatch.setattr(Image.Image, "save", _nth(
            [], nth, code, Image.Image.save, failing=_failing_save(code)))
    elif point == "fsync":
        monkeypatch.setattr(outputs.os, "fsync", _nth([], nth, code, os.fsync))
    elif point == "rename":
        monkeypatch.setattr(outputs.os, "replace", _nth([], 1, code, os.replace))
    else:
        monkeypatch.setattr(outputs.os, "fsync", _truncate_then_sync(os.fsync))
    with pytest.raises(OutputError) as info:
        render_into(tmp_path, name)
    message = str(info.value)
    assert message.startswith(f"cannot write {tmp_path}/x")
    if code:
        assert message.endswith(f": {CAUSES[code]}")
    else:
        assert ": the written file does not read back (" in message
    assert final.read_bytes() == b"an earlier render"
    assert left_over(tmp_path) == [final.name]


FAKE_FFMPEG = """\
    #!{python}
    import os, sys
    if "rawvideo" not in sys.argv:  # the verification: the real ffmpeg
        os.execv({real!r}, [{real!r}] + sys.argv[1:])
    w, h = map(int, sys.argv[sys.argv.index("-s") + 1].split("x"))
    with open(sys.argv[-1], "wb") as out:
        out.write(b"\\0\\0\\0\\x18ftypisom")
        n = 0
        while sys.stdin.buffer.read(w * h * 3):
            n += 1
            if {mode!r} == "write" and n == 2:
                out.write(b"\\0" * 100)
                sys.stderr.write("av_interleaved_write_frame(): {cause}\\n")
                sys.exit(1)
    if {mode!r} == "trailer":
        sys.stderr.write("Error writing trailer of x.mp4: {cause}\\n")
        sys.exit(1)
    if {mode!r} == "crash":
        sys.exit(187)
    """


@pytest.mark.parametrize("mode,code", [("write", errno.ENOSPC), ("write", errno.EIO),
                                       ("trailer", errno.ENOSPC), ("trailer", errno.EIO),
                                       ("crash", None), ("no-container", None)])
def test_mp4_faults(tmp_path, monkeypatch, mode, code):
    import imageio_ffmpeg

    cause = {errno.ENOSPC: "No space left on device", errno.EIO: "Input/output error",
             None: ""}[code]
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text(textwrap.dedent(FAKE_FFMPEG).format(
        python=sys.executable, real=imageio_ffmpeg.get_ffmpeg_exe(), mode=mode, cause=cause))
    fake.chmod(0o755)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: str(fake))
    out = tmp_path / "out"
    out.mkdir()
    (out / "x.mp4").write_bytes(b"an earlier render")
    with pytest.raises(OutputError) as info:
        render_into(out, "x.mp4", n=6)
    message = str(info.value)
    assert message.startswith(f"cannot write {out}/x.mp4: ")
    if code:
        assert CAUSES[code] in message
    elif mode == "crash":
        assert "ffmpeg failed (exit status 187)" in message
    else:
        assert "the finished video holds 0 of 6 frames" in message  # exit 0, no moov atom
    assert (out / "x.mp4").read_bytes() == b"an earlier render"
    assert left_over(out) == ["x.mp4"]


def test_an_interrupted_frame_loses_only_itself(tmp_path, monkeypatch):
    sink = FrameSink(str(tmp_path / "x_%02d.png"), 30.0)
    first, second = frames(2)
    sink.add(first)
    from PIL import Image

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(Image.Image, "save", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sink.add(second)
    monkeypatch.undo()
    assert [p.name for p in sink.close(keep=True)] == ["x_00.png"]
    assert left_over(tmp_path) == ["x_00.png"]


# --------------------------------------------------------------------------------------------
# Checked before any rendering


@pytest.mark.parametrize("kind", list(KINDS))
def test_read_only_folder(tmp_path, kind):
    folder = tmp_path / "ro"
    folder.mkdir()
    with read_only(folder):
        with pytest.raises(ParameterError, match="cannot write in"):
            FrameSink(str(folder / KINDS[kind]), 30.0)
        line = one_line(run_cli_here("render", "--frames", "1", "--output",
                                str(folder / KINDS[kind]), *SMALL))
        cause = "read-only file system" if os.geteuid() == 0 else "permission denied"
        assert line == (f"pywgsmoke: error: --output={folder / KINDS[kind]}: cannot write in "
                        f"{folder}: {cause}")


@pytest.mark.parametrize("kind", ["png", "pattern", "mp4", "gif"])
def test_output_that_is_a_folder(tmp_path, kind):
    name = KINDS[kind]
    target = tmp_path / (name % 0 if kind == "pattern" else name)
    target.mkdir()
    line = one_line(run_cli_here("render", "--frames", "3", "--output", str(tmp_path / name),
                            *SMALL))
    assert line.endswith(f"{target} is a folder")
    assert left_over(tmp_path) == [target.name] and not any(target.iterdir())


def test_no_room_for_one_frame(tmp_path, monkeypatch):
    monkeypatch.setattr(outputs, "free_bytes", lambda folder: 1000)
    with pytest.raises(ParameterError, match="no space left in .* at least 73.0 KiB needed"):
        from pywgsmoke.video import check_output, frame_bytes

        check_output(str(tmp_path / "x.mp4"), need_bytes=frame_bytes(64, 48))


def one_line(r, code=2):
    assert r.returncode == code, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


# --------------------------------------------------------------------------------------------
# The real thing: a disk that fills up during the render, signals to a rendering process


def start_render(output, frames, *extra):
    proc = subprocess.Popen(
        [sys.executable, "-m", "pywgsmoke", "render", "--frames", str(frames),
         "--size", "64x48", "--output", str(output), *extra],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=dict(os.environ))
    first = proc.stderr.readline()  # the progress line after the first frame
    assert first.startswith("render 1/"), first + proc.stderr.read()
    return proc


@pytest.mark.parametrize("kind", ["mp4", "pattern", "gif"])
@pytest.mark.slow
def test_disk_fills_during_the_render(tmp_path, device, kind):
    with small_tmpfs(tmp_path, "1m") as folder:
        proc = start_render(folder / KINDS[kind], 12)
        fill(folder)
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 1, (out, err)
        *progress, last = err.strip().splitlines()
        assert all(line.startswith("render ") for line in progress), err
        assert last.startswith(f"pywgsmoke: error: cannot write {folder}/x"), err
        assert last.endswith(": no space left on the device")
        assert left_over(folder) == ["filler"]
        assert out == ""


@pytest.mark.parametrize("signals,code", [(("SIGINT", "SIGINT"), 130), (("SIGTERM",), 143)])
@pytest.mark.slow
def test_signals_keep_a_playable_video(tmp_path, device, signals, code):
    out = tmp_path / "long.mp4"
    proc = start_render(out, 100000)
    seen = []
    try:
        for i, name in enumerate(signals):
            proc.send_signal(getattr(signal, name))
            if i + 1 < len(signals):
                # The next signal once this one is taken: its message is on stderr.
                while "stopping after the frame in progress" not in (line := proc.stderr
                                                                     .readline()):
                    assert line, "the render ended before it took the signal"
                    seen.append(line)
        _, err = proc.communicate(timeout=300)
        err = "".join(seen) + err
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("pywgsmoke: interrupted after ") and last.endswith(f"kept {out}")
    done = int(last.split("after ")[1].split()[0])
    assert done >= 1
    assert imageio.get_reader(out).count_frames() == done
    assert left_over(tmp_path) == ["long.mp4"]


@pytest.mark.slow
def test_interrupted_pattern_names_its_files_in_one_line(tmp_path, device):
    proc = start_render(tmp_path / "f_%03d.png", 40)
    while not proc.stderr.readline().startswith("render 8/40"):  # eight frames at least
        assert proc.poll() is None
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130
    last = err.strip().splitlines()[-1]
    names = left_over(tmp_path)
    assert last.endswith(f"kept {len(names)} files, {tmp_path}/{names[0]} .. "
                         f"{tmp_path}/{names[-1]}")
    assert names == [f"f_{i:03d}.png" for i in range(len(names))] and 8 <= len(names) < 40
