"""examples/notebook.ipynb, run headless in a Jupyter kernel as a user runs it: the widget
shows frames of its default size before any browser has reported one."""

import base64
import io
import json
import sys
from pathlib import Path

import nbformat
import numpy as np
from nbclient import NotebookClient
from PIL import Image

NOTEBOOK = Path(__file__).parent.parent / "examples" / "notebook.ipynb"


def kernel(tmp_path, monkeypatch) -> str:
    # A kernel of this interpreter, whatever "python3" kernels the machine has installed.
    spec = tmp_path / "kernels" / "pywgsmoke-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "pywgsmoke test", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    return "pywgsmoke-test"


def outputs(cell, kind):
    return [o for o in cell.outputs if kind in o.get("data", {})]


def decode(data: str) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))))


def test_notebook_runs_headless_with_frames_of_the_default_size(device, tmp_path, monkeypatch):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    # The snapshot's image replaces its placeholder when the kernel's loop draws the next
    # frame; the kernel sends that update as the snapshot cell's output, which nbclient only
    # takes while that cell runs. A browser takes it whenever it comes: here the cell waits
    # for the frame (on a slow adapter it may come after the cell would have ended).
    assert code[4].source.strip() == "app.canvas.snapshot()"
    code[4].source = ("frames_before = app.frames\n"
                      "app.canvas.snapshot()\n"
                      "import asyncio\n"
                      "for _ in range(1200):\n"
                      "    if app.frames > frames_before:\n"
                      "        break\n"
                      "    await asyncio.sleep(0.1)\n"
                      "await asyncio.sleep(0.5)")
    # The last cell's snapshot is drawn once the kernel's loop runs: let it, as a browser
    # would, for as long as a first frame takes on a busy CPU adapter.
    nb.cells.append(nbformat.v4.new_code_cell(
        "import asyncio\n"
        "for _ in range(1200):\n"
        "    if app.frames:\n"
        "        break\n"
        "    await asyncio.sleep(0.1)\n"
        "await asyncio.sleep(1.0)  # the frame goes out after the draw\n"
        "print('frames drawn:', app.frames)"))
    NotebookClient(nb, timeout=300, kernel_name=kernel(tmp_path, monkeypatch),
                   resources={"metadata": {"path": str(tmp_path)}}).execute()

    widget = outputs(code[0], "application/vnd.jupyter.widget-view+json")
    assert widget, "the first cell does not show the widget"
    assert "frames of 640 x 360 px" in code[1].outputs[0]["text"]

    still = outputs(code[3], "image/png")
    assert still, "no still frame"
    image = decode(still[0]["data"]["image/png"])
    assert image.shape[:2] == (360, 640)
    assert image.std() > 5  # a picture, not a flat colour

    html = outputs(code[4], "text/html")[0]["data"]["text/html"]
    assert "<img" in html, html[:200]
    src = html.split("base64,", 1)[1].split("'", 1)[0]
    frame = decode(src.replace("\n", ""))
    assert frame.shape[:2] == (360, 640)  # the widget's own frame: not 1 x 1 px
    assert frame.std() > 5
    # (Its stderr may say first that frames go as PNG, simplejpeg being missing.)
    printed = "".join(o.get("text", "") for o in nb.cells[-1].outputs)
    assert "frames drawn: 1" in printed, printed
