"""The viewer's keys as the help shows them, and the views they pick.

The views are the renderer's (pywgsmoke.render.composite.VIEWS): ``v`` cycles through them
and ``1``..``N`` pick one, N the number of views.
"""

from __future__ import annotations

from ..render.composite import VIEWS

_VIEW_NAMES = ", ".join(view.replace("_", " ") for view in VIEWS)
_VIEW_KEYS = f"1-{len(VIEWS)}"

#: (input, what it does) for the help in the terminal and in the panel.
HELP_ROWS = (
    ("drag", "orbit"),
    ("right-drag", "pan (or shift-drag)"),
    ("wheel", "zoom"),
    ("ctrl-drag", "move a sphere: it pushes the smoke"),
    ("alt-drag", "a fan blowing where you point (or middle)"),
    ("space", "pause / resume"),
    ("s", "one step (pauses)"),
    ("r", "reset the simulation"),
    ("c", "reset the camera"),
    ("arrows", "move the sun"),
    ("[ ]", "halve / double the slices"),
    (f"v, {_VIEW_KEYS}", f"view: {_VIEW_NAMES}"),
    ("h", "help on / off"),
    ("Escape", "quit"),
)

HELP = "\n".join(f"{key:11s} {action}" for key, action in HELP_ROWS)

#: The keys in one line, for the title bar while help is on (a title has one line).
HELP_TITLE = ("pywgsmoke keys: drag orbit, right/shift-drag pan, wheel zoom, ctrl-drag a sphere, "
              "middle/alt-drag fan, space pause, s step, r reset, c camera, arrows sun, "
              f"[ ] slices, v/{_VIEW_KEYS} view, h help, Esc quit")

#: Arrow key -> (degrees around the vertical, degrees up) the sun turns.
SUN_TURNS = {"ArrowLeft": (-10, 0), "ArrowRight": (10, 0), "ArrowUp": (0, 5),
             "ArrowDown": (0, -5)}


def view_for_key(key: str, current: str) -> str | None:
    """The view (one of VIEWS) ``key`` picks while ``current`` is shown: the next one for
    ``v``, the n-th for digit n (1-based); None for any other key."""
    if key == "v":
        return VIEWS[(VIEWS.index(current) + 1) % len(VIEWS)]
    if len(key) == 1 and key.isascii() and key.isdigit() and 1 <= int(key) <= len(VIEWS):
        return VIEWS[int(key) - 1]
    return None
