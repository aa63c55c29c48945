"""Windows and their toolkits: which rendercanvas backend draws the window, whether a display
answers, and the event loop that ends with the shell's status on a signal.

Nothing here imports wgpu: the command line's parser reads BACKENDS and WINDOW_SIZE without
loading a GPU stack.
"""

from __future__ import annotations

#: The Qt bindings in the order ``--backend qt`` tries them (rendercanvas's order).
QT_BINDINGS = ("PySide6", "PyQt6", "PySide2", "PyQt5")

#: The names ``open_window`` (and ``pywgsmoke run --backend``) accepts.
BACKENDS = ("auto", "glfw", "qt", *(b.lower() for b in QT_BINDINGS))

#: The window's size unless asked otherwise, logical px.
WINDOW_SIZE = (1280, 720)


class NoDisplayError(RuntimeError):
    """No window system is available."""


class BackendError(NoDisplayError):
    """The window toolkit asked for is not installed or does not load."""


def backend_module(backend: str = "auto"):
    """The rendercanvas backend module (with its ``RenderCanvas`` and ``loop``) for ``backend``.

    "glfw": glfw (a dependency of pywgsmoke). "qt": the first Qt binding of QT_BINDINGS that
    imports. "pyside6", "pyqt6", "pyside2", "pyqt5": that binding. "auto": rendercanvas's own
    choice, which is glfw unless RENDERCANVAS_BACKEND names another (a Qt name there is
    treated as above). BackendError names what is missing.
    """
    import importlib
    import os

    name = backend.strip().lower()
    if name not in BACKENDS:
        raise ValueError(f"backend={backend!r}: one of {', '.join(BACKENDS)}")
    if name == "auto":
        chosen = os.environ.get("RENDERCANVAS_BACKEND", "").strip().lower()
        if chosen not in BACKENDS[1:]:
            return importlib.import_module("rendercanvas.auto")
        # rendercanvas.auto would import rendercanvas.qt before any binding, fail, and fall
        # back to glfw without a word; pick the binding here instead.
        name = chosen
    if name == "glfw":
        try:
            return importlib.import_module("rendercanvas.glfw")
        except ImportError as exc:
            raise BackendError(f"backend glfw does not load: {exc}") from None
    if name == "qt":
        broken = []
        for binding in QT_BINDINGS:
            try:
                return _qt_backend(binding)
            except BackendError as exc:
                if _installed(binding):
                    broken.append(str(exc))
        if broken:
            raise BackendError("; ".join(broken))
        raise BackendError(
            f"backend qt: no Qt binding installed (tried {', '.join(QT_BINDINGS)}); "
            'pip install "pywgsmoke[qt]" installs PySide6')
    binding = {b.lower(): b for b in QT_BINDINGS}[name]
    return _qt_backend(binding)


def _installed(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _qt_backend(binding: str):
    import importlib

    if not _installed(binding):
        raise BackendError(f"backend {binding.lower()}: {binding} is not installed "
                           f"(pip install {binding})")
    try:
        importlib.import_module(f"{binding}.QtWidgets")
    except ImportError as exc:
        # Installed but missing a system library: the loader's message names it.
        raise BackendError(f"backend {binding.lower()}: {binding} does not import ({exc})") \
            from None
    return importlib.import_module(f"rendercanvas.{binding.lower()}")


def open_window(config, title: str = "pywgsmoke", backend: str = "auto",
                size: tuple[int, int] = WINDOW_SIZE):
    """Create the window canvas; NoDisplayError without a display, BackendError without the
    toolkit.

    ``backend``: one of BACKENDS (see :func:`backend_module`). ``size``: (width, height),
    logical px.
    """
    import os

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and \
            os.name == "posix" and not _is_macos():
        raise NoDisplayError(
            "no display: the window needs a desktop session; use `pywgsmoke render` for "
            "offscreen frames and videos")
    if os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and \
            os.name == "posix" and not _is_macos():
        check_x_display(os.environ["DISPLAY"])
    module = backend_module(backend)
    canvas = module.RenderCanvas(size=tuple(size), title=title, update_mode="continuous",
                                 max_fps=120)
    return canvas, module.loop


def check_x_display(display: str) -> None:
    """NoDisplayError unless an X server answers at ``display``: glfw and Qt abort the whole
    process (a failed C assertion) when none does, so ask Xlib first."""
    import ctypes
    import ctypes.util

    try:
        xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    except OSError:
        raise NoDisplayError(f"DISPLAY={display}: the window needs libX11, which is not "
                             "installed") from None
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        raise NoDisplayError(
            f"DISPLAY={display}: no X server answers there; start one, fix DISPLAY, or use "
            "`pywgsmoke render` for offscreen frames and videos")
    xlib.XCloseDisplay(handle)


def _is_macos() -> bool:
    import sys

    return sys.platform == "darwin"


def run_loop(loop) -> int:
    """``loop.run()`` until the window closes: 0, or 128 + the signal (SIGINT, SIGTERM) that
    closed it, as the other commands exit (130 for Ctrl-C).

    rendercanvas replaces a Python SIGINT handler while its loop runs (and then closes the
    windows without saying why), so ours is installed from inside the running loop.
    """
    import signal

    from ..stopping import SIGNALS, exit_code

    received: list[int] = []
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}

    def on_signal(signum, _frame):
        received.append(signum)
        loop.stop()

    def install():
        for sig in SIGNALS:
            signal.signal(sig, on_signal)

    loop.call_soon(install)
    try:
        loop.run()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return exit_code(received[0]) if received else 0
