"""`pywgsmoke render`: files, frame counts, determinism, bad input (through cli.main in this
process), and Ctrl-C (a subprocess)."""

import numpy as np
import pytest
from test_cli import run_cli_here

imageio = pytest.importorskip("imageio.v2")

SMALL = ("--size", "96x64", "--quiet")


def test_png_pattern_writes_every_frame(tmp_path, device):
    r = run_cli_here("render", "--frames", "3", "--output", str(tmp_path / "f_%03d.png"), *SMALL)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["f_000.png", "f_001.png", "f_002.png"]
    img = imageio.imread(tmp_path / "f_002.png")
    assert img.shape == (64, 96, 3)
    assert img.std() > 5  # a picture, not a flat colour


@pytest.mark.slow
def test_mp4_frame_count_reads_back(tmp_path, device):
    out = tmp_path / "clip.mp4"
    r = run_cli_here("render", "--frames", "7", "--output", str(out), *SMALL)
    assert r.returncode == 0, r.stderr
    reader = imageio.get_reader(out)
    assert reader.count_frames() == 7
    frame = reader.get_data(6)
    assert frame.shape == (64, 96, 3) and frame.std() > 5
    assert not list(tmp_path.glob(".*part*"))


def test_gif(tmp_path, device):
    out = tmp_path / "clip.gif"
    r = run_cli_here("render", "--frames", "3", "--output", str(out), *SMALL)
    assert r.returncode == 0, r.stderr
    frames = imageio.mimread(out)
    assert len(frames) == 3


@pytest.mark.slow
def test_same_seed_same_frames(tmp_path, device):
    def render(name, seed):
        out = tmp_path / name
        r = run_cli_here("render", "--frames", "2", "--start", "0.3", "--seed", str(seed),
                    "--output", str(out), *SMALL)
        assert r.returncode == 0, r.stderr
        return imageio.imread(out).astype(int)

    a, b, c = render("a.png", 5), render("b.png", 5), render("c.png", 6)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0  # another seed, other smoke


BAD = [
    (("--size", "0x64"), "--size=0x64"),
    (("--size", "100000x64"), "--size=100000x64"),
    (("--size", "big"), "--size=big"),
    (("--frames", "0"), "--frames=0"),
    (("--frames", "-2"), "--frames=-2"),
    (("--fps", "0"), "--fps=0.0"),
    (("--start", "-1"), "--start=-1.0"),
    (("--size", "95x64", "--output", "{tmp}/odd.mp4"), "even width"),
    (("--output", "{tmp}/no/such/dir/x.png"), "does not exist"),
    (("--output", "{tmp}/x.avi"), "unknown suffix '.avi'"),
    (("--output", "{tmp}/x_%d.jpg"), "frame patterns write .png"),
    (("--scene", "{tmp}/missing.toml"), "scene file not found"),
    (("--scene", "{tmp}/broken.toml"), "not valid TOML"),
    (("--scene", "{tmp}/range.toml"), "render.slices"),
    (("--scene", "{tmp}/unknown.toml"), "emitter.colour: unknown key"),
]


@pytest.mark.parametrize("args,match", BAD, ids=[b[1] for b in BAD])
def test_bad_input_exit_2_one_line_no_file(tmp_path, args, match):
    (tmp_path / "broken.toml").write_text("[render\n")
    (tmp_path / "range.toml").write_text("[render]\nslices = 0\n")
    (tmp_path / "unknown.toml").write_text("[emitter]\ncolour = 1\n")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if "--output" not in args:
        args += ["--output", str(tmp_path / "out.png")]
    before = set(tmp_path.iterdir())
    r = run_cli_here("render", "--frames", "1", "--quiet", *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert match in lines[0]
    assert "Traceback" not in r.stderr
    assert set(tmp_path.iterdir()) == before  # nothing written


@pytest.mark.slow
def test_ctrl_c_leaves_a_playable_video(tmp_path, device):
    import os
    import signal
    import subprocess
    import sys

    out = tmp_path / "long.mp4"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pywgsmoke", "render", "--frames", "100000", "--size", "64x48",
         "--output", str(out)],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=dict(os.environ))
    try:
        first = proc.stderr.readline()  # the progress line after the first frame
        assert first.startswith("render 1/"), first
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert "interrupted after" in err and "Traceback" not in err
    frames = imageio.get_reader(out).count_frames()
    assert frames >= 1


def test_matte_beside_each_frame(tmp_path, device):
    # The smoke's coverage as 16-bit grey beside each frame: clear air 0, the plume's core
    # near opaque, the same picture at the frame's size.
    from PIL import Image

    r = run_cli_here("render", "--frames", "2", "--start", "1.5", "--matte",
                     "--output", str(tmp_path / "f_%02d.png"), *SMALL)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["f_00.png", "f_00_matte.png", "f_01.png", "f_01_matte.png"]
    with Image.open(tmp_path / "f_01_matte.png") as im:
        assert im.mode in ("I;16", "I;16B", "I") and im.size == (96, 64)
        matte = np.asarray(im).astype(np.float64) / 65535.0
    assert matte[0, 0] == 0.0 and matte[:, :5].max() < 0.05  # the sky above and beside
    assert matte.max() > 0.5 and 0.005 < (matte > 0.3).mean() < 0.5
    frame = imageio.imread(tmp_path / "f_01.png").astype(np.float64).mean(axis=2)
    sky = frame[matte < 0.01].std()
    assert frame[matte > 0.3].mean() > frame[matte < 0.01].mean() - 3 * sky  # smoke is there
    # Where the frame has it: the young plume stands on the emitter's image and rises from it
    # (a matte flipped or shifted would not).
    from pywgsmoke import scenefile
    from pywgsmoke.render.frame import world_to_pixel

    config = scenefile.default()
    x, y = world_to_pixel(config.camera, (96, 64), config.sim.emitter_position)[:2]
    rows, cols = np.nonzero(matte > 0.3)
    assert abs(rows.max() - y) <= 2 and abs(cols.mean() - x) <= 3 and rows.mean() < y - 4
    r = run_cli_here("render", "--frames", "1", "--matte", "--output",
                     str(tmp_path / "one.png"), *SMALL)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "one_matte.png").is_file()


def test_matte_needs_png_frames(tmp_path, device):
    r = run_cli_here("render", "--frames", "1", "--matte", "--output", str(tmp_path / "c.mp4"),
                     *SMALL)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "--matte" in r.stderr and "c.mp4" in r.stderr
    assert not list(tmp_path.iterdir())
