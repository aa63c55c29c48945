"""The window's exits and the adapter the renderer cannot use: one line and a status that
agrees with the other commands (2 for no display, 130 for Ctrl-C, 143 for SIGTERM)."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from test_cli import run_cli

from pywgsmoke import app, cli
from pywgsmoke.errors import ParameterError


def free_display() -> str:
    """An X display number no server listens on."""
    for n in range(55, 100):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            return f":{n}"
    pytest.fail("no free X display number")


@pytest.mark.slow
def test_no_x_server_at_display_is_one_line_exit_2(tmp_path):
    display = free_display()
    env = {**os.environ, "DISPLAY": display}
    env.pop("WAYLAND_DISPLAY", None)
    env.pop("RENDERCANVAS_FORCE_OFFSCREEN", None)  # the real backend, which would abort
    r = subprocess.run([sys.executable, "-m", "pywgsmoke", "run"], capture_output=True,
                       text=True, timeout=300, env=env)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert r.stderr.strip().splitlines() == [
        f"pywgsmoke: error: DISPLAY={display}: no X server answers there; start one, fix "
        "DISPLAY, or use `pywgsmoke render` for offscreen frames and videos"]


def test_check_x_display_refuses_a_display_without_server():
    with pytest.raises(app.NoDisplayError, match="no X server answers"):
        app.check_x_display(free_display())


def loop_with_a_window():
    from rendercanvas.asyncio import AsyncioLoop
    from rendercanvas.offscreen import OffscreenCanvasGroup, OffscreenRenderCanvas

    loop = AsyncioLoop()

    class Window(OffscreenRenderCanvas):
        _rc_canvas_group = OffscreenCanvasGroup(loop)

    return loop, Window(size=(8, 8), update_mode="continuous", max_fps=60)


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_closes_the_window_with_the_shells_status(sig, code):
    loop, window = loop_with_a_window()
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    loop.call_later(0.2, os.kill, os.getpid(), sig)
    assert app.run_loop(loop) == code
    assert window.get_closed()
    assert {s: signal.getsignal(s) for s in before} == before


def test_closing_the_window_exits_0():
    loop, window = loop_with_a_window()
    loop.call_later(0.2, window.close)
    assert app.run_loop(loop) == 0


class FakeDevice:
    def __init__(self, backend):
        self.adapter_info = {"backend_type": backend, "device": "some GPU"}


def test_the_opengl_adapter_is_refused_by_name():
    with pytest.raises(ParameterError, match=r"the OpenGL adapter \(some GPU\) cannot run the "
                       "renderer"):
        cli.check_renderer_adapter(FakeDevice("OpenGL"))
    cli.check_renderer_adapter(FakeDevice("Vulkan"))


@pytest.mark.slow
def test_render_on_the_opengl_adapter_is_one_line(tmp_path, device):
    from pywgsmoke import gpu

    if not any("OpenGL" in gpu.describe_adapter(a) for a in gpu.enumerate_adapters()):
        pytest.skip("no OpenGL adapter on this machine")
    r = run_cli("--adapter", "OpenGL", "render", "--frames", "1", "--size", "32x32",
                "--output", str(tmp_path / "x.png"))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot run the renderer" in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []
