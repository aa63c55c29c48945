"""The live window with the Qt backend, under a real X server (Xvfb): the Qt canvas draws the
smoke on screen, and keys typed into it reach the viewer. Skips without Xvfb or without any Qt
binding (CI has neither); with both, a broken Qt (a missing libxcb-* library) fails."""

import importlib.util
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from pywgsmoke.app import QT_BINDINGS

CHILD = r"""
import json, sys
from pywgsmoke import scenefile
from pywgsmoke.app import HELP_TITLE, SmokeApp, open_window

out = sys.argv[1]
config = scenefile.replace_sim(scenefile.default(), max_particles=3000)
canvas, loop = open_window(config, backend="qt", size=(400, 240))
app = SmokeApp(canvas, config, gui=False, help_stream=sys.stderr)

from rendercanvas import qt
from rendercanvas.qt import Keys, KeyboardModifiers, QtCore, QtGui, QtWidgets

result = {"module": type(canvas).__module__, "binding": qt.libname}

def press(key, text):
    for kind in (QtCore.QEvent.Type.KeyPress, QtCore.QEvent.Type.KeyRelease):
        event = QtGui.QKeyEvent(kind, key, KeyboardModifiers.NoModifier, text)
        QtWidgets.QApplication.sendEvent(canvas._subwidget, event)

def step():
    if app.frames < 4:
        loop.call_later(0.1, step)
        return
    if "screen" not in result:
        geometry = canvas.geometry()
        image = QtWidgets.QApplication.primaryScreen().grabWindow(0)
        image.save(out + ".png")
        result["screen"] = out + ".png"
        result["geometry"] = [geometry.x(), geometry.y(), geometry.width(), geometry.height()]
        result["size"] = list(canvas.get_logical_size())
        result["alive"] = app.sim.alive_count
        press(Keys.Key_H, "h")
        press(Keys.Key_Space, " ")
        loop.call_later(0.3, step)
        return
    result["help"] = app.show_help
    result["title_is_help"] = canvas.windowTitle() == HELP_TITLE
    result["paused"] = app.paused
    with open(out, "w") as f:
        json.dump(result, f)
    press(Keys.Key_Escape, "")

loop.call_later(0.1, step)
loop.run()
"""


def qt_binding():
    return next((b for b in QT_BINDINGS if importlib.util.find_spec(b) is not None), None)


@pytest.fixture
def xserver():
    if shutil.which("Xvfb") is None:
        pytest.skip("no Xvfb (apt-get install xvfb)")
    if qt_binding() is None:
        pytest.skip(f"no Qt binding ({', '.join(QT_BINDINGS)}); pip install 'pywgsmoke[qt]'")
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "800x600x24",
                               "-nolisten", "tcp"], pass_fds=(write,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as pipe:
        display = pipe.readline().strip()
    if not display:
        server.kill()
        pytest.fail("Xvfb did not start")
    yield f":{display}"
    server.terminate()
    server.wait(10)


def test_qt_window_draws_and_takes_keys(device, xserver, tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("RENDERCANVAS_FORCE_OFFSCREEN", "WAYLAND_DISPLAY", "RENDERCANVAS_BACKEND")}
    env["DISPLAY"] = xserver
    out = tmp_path / "result.json"
    r = subprocess.run([sys.executable, "-c", CHILD, str(out)], env=env, capture_output=True,
                       text=True, timeout=300)
    if "Could not load the Qt platform plugin" in r.stderr:
        pytest.fail("Qt is installed but its xcb platform plugin does not load; on Debian/"
                    "Ubuntu: apt-get install libxcb-icccm4 libxcb-keysyms1\n" + r.stderr[-2000:])
    assert r.returncode == 0, r.stderr[-4000:]  # Escape closed the window, the loop ended
    result = json.loads(out.read_text())
    assert result["module"].startswith("rendercanvas.qt"), result
    assert result["binding"] == qt_binding()
    assert result["size"] == [400.0, 240.0]
    assert result["alive"] > 0
    assert result["help"] and result["title_is_help"] and result["paused"]
    assert "reset the camera" in r.stderr  # h printed the keys

    import imageio.v3 as iio

    screen = iio.imread(result["screen"])[..., :3].astype(int)
    x, y, w, h = result["geometry"]
    window = screen[y:y + h, x:x + w]
    assert window.shape[:2] == (240, 400)
    assert window.std() > 5  # the scene on screen, not an empty window
    outside = np.delete(screen, np.s_[y:y + h], axis=0)
    assert window.mean() - outside.mean() > 20  # Xvfb's black background elsewhere
