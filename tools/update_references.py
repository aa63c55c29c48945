"""Regenerate the reference images of tests/test_render_reference.py (tests/reference/*.png).

Run on lavapipe only (the comparisons run only there):
    .venv/bin/python tools/update_references.py [NAME ...]
Without names it takes every reference but the report's (``report_*``): those are the pictures
the report's renderer drew, which ``RenderParams.report_look()`` must still draw; name one to take
it again on purpose. Look at the images before committing them.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

# The test helpers (tests/groups.py, tests/references.py) are imported from tests/.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

def main(argv: list[str]) -> int:
    if not os.environ.get("XDG_RUNTIME_DIR"):
        path = tempfile.mkdtemp(prefix="xdg-")
        os.chmod(path, 0o700)
        os.environ["XDG_RUNTIME_DIR"] = path
    import imageio.v3 as iio
    import references

    from pywgsmoke import gpu

    device = gpu.get_device()
    if not references.is_lavapipe(device):
        print(f"refusing: the adapter is {gpu.describe_adapter(gpu.choose_adapter())}, "
              "references are taken on lavapipe (llvmpipe)", file=sys.stderr)
        return 2
    states = references.states()
    names = argv or [n for n in states if not n.startswith("report_")]
    unknown = [n for n in names if n not in states]
    if unknown:
        print(f"unknown state(s) {unknown}; known: {list(states)}", file=sys.stderr)
        return 2
    references.REFERENCE_DIR.mkdir(parents=True, exist_ok=True)
    for name in names:
        image = references.render_state(device, states[name])
        path = references.REFERENCE_DIR / f"{name}.png"
        iio.imwrite(path, image)
        print(f"wrote {path} ({image.shape[1]}x{image.shape[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
