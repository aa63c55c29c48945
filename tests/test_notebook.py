"""examples/notebook.ipynb, run headless in a Jupyter kernel as `jupyter execute` runs it: the
snapshot cell keeps a frame of the size asked for, though no browser has shown the widget."""

import base64
import io
import json
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest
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


@pytest.mark.slow
def test_notebook_runs_headless_with_snapshots_of_the_default_size(device, tmp_path,
                                                                    monkeypatch):
    # Run as it is: the snapshot's frame is drawn and read back within its cell, so nothing
    # here waits for the kernel's loop or the clock.
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[-1].source.strip() == "app.snapshot()"
    NotebookClient(nb, timeout=600, kernel_name=kernel(tmp_path, monkeypatch),
                   resources={"metadata": {"path": str(tmp_path)}}).execute()

    widget = outputs(code[0], "application/vnd.jupyter.widget-view+json")
    assert widget, "the first cell does not show the widget"

    still = outputs(code[2], "image/png")
    assert still, "no still frame"
    image = decode(still[0]["data"]["image/png"])
    assert image.shape[:2] == (360, 640)
    assert image.std() > 5  # a picture, not a flat colour

    shown = outputs(code[-1], "text/html")
    assert shown, code[-1].outputs
    html = shown[0]["data"]["text/html"]
    assert "<img" in html, html[:200]  # the frame, not the widget's placeholder
    src = html.split("base64,", 1)[1].split("'", 1)[0]
    frame = decode(src.replace("\n", ""))
    assert frame.shape[:2] == (360, 640)  # the size asked for: not 1 x 1 px
    assert frame.std() > 5


def test_before_a_browser_the_app_draws_at_the_size_asked_for(device):
    from rendercanvas.offscreen import RenderCanvas

    from pywgsmoke import scenefile
    from pywgsmoke.app import SmokeApp, notebook

    app = notebook(size=(64, 36), device=device, gui=False)
    try:
        assert app.canvas.get_physical_size() == (1, 1)  # the widget: no browser has shown it
        assert app.renderer.size == (64, 36)
        image = app.renderer.render(app.sim, app.camera)
        assert image.shape[:2] == (36, 64)
    finally:
        app.canvas.close()
    canvas = RenderCanvas(size=(32, 18))
    window = SmokeApp(canvas, scenefile.default(), device=device, gui=False)
    with pytest.raises(TypeError, match="notebook widget"):
        window.snapshot()
    canvas.close()
