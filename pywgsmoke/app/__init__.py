"""The desktop window and the notebook widget: the simulation live, an orbit camera, keys, the
title and a panel.

Controls: drag to orbit; right-drag or shift-drag to pan; wheel to zoom; ctrl-drag a sphere to
move it through the smoke (it pushes the smoke); hold the middle button (or alt-drag) for a fan
blowing air where the cursor points. Keys: space pause, s single step (while paused), r reset
the simulation, c reset the camera, arrows move the sun, [ and ] fewer / more slices, v (or
1..N) the view: the final image or one of the renderer's diagnostic textures
(pywgsmoke.render.composite.VIEWS); h help (a window of the keys beside the panel with the gui
extra, else printed to the terminal and shown in the title); Escape closes the window.

Modules: ``backends`` (the window's toolkit, the display check, the event loop), ``viewer``
(:class:`SmokeApp`, the frame; :func:`notebook`), ``interaction`` (the pointer's geometry),
``panel`` (the imgui panel, built from the parameters' declarations), ``keys`` (the
keys' help and the views they pick).

The backends' names load at once; the viewer's load when first used, since they import the
renderer and wgpu, which the command line's parser must not wait for.
"""

from __future__ import annotations

import importlib

from .backends import (
    BACKENDS,
    QT_BINDINGS,
    WINDOW_SIZE,
    BackendError,
    NoDisplayError,
    backend_module,
    check_x_display,
    open_window,
    run_loop,
)

#: Names loaded from the package's modules when first asked for.
_LAZY = {
    "SmokeApp": "viewer", "notebook": "viewer", "MAX_SIM_PER_FRAME": "viewer",
    "NOTEBOOK_SIZE": "viewer", "STATS_INTERVAL": "viewer",
    "HELP": "keys", "HELP_ROWS": "keys", "HELP_TITLE": "keys", "VIEWS": "keys",
    "FAN_SPEED": "interaction", "FAN_RADIUS": "interaction", "FAN_REACH": "interaction",
    "MAX_SPHERE_SPEED": "interaction", "COMPACT_WIDTH": "panel",
}

__all__ = ["BACKENDS", "QT_BINDINGS", "WINDOW_SIZE", "BackendError", "NoDisplayError",
           "backend_module", "check_x_display", "open_window", "run", "run_loop", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *_LAZY})


def run(config, backend: str = "auto", size: tuple[int, int] = WINDOW_SIZE,
        gui: bool | None = None) -> int:
    """Open the window on ``config`` and run until it is closed.

    ``size``: the window's (width, height), logical px. ``gui``: the imgui panel (None: when
    imgui-bundle is installed; False: the title bar only). Returns the exit status (see
    :func:`run_loop`).
    """
    import sys

    # Both looked up on the package when called, so a replacement set there (a test's window)
    # is the one used.
    package = sys.modules[__name__]
    canvas, loop = package.open_window(config, backend=backend, size=size)
    package.SmokeApp(canvas, config, gui=gui)
    return run_loop(loop)
