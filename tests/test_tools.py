"""The scripts in tools/: every name they import from the package exists, and each answers
--help. Most import the package lazily inside functions that only a full (minutes-long) run
reaches, so a renamed module would otherwise go unnoticed until someone measures."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

TOOLS = Path(__file__).resolve().parents[1] / "tools"
SCRIPTS = sorted(TOOLS.glob("*.py"))


def package_imports(path: Path) -> list[tuple[int, str, str]]:
    """(line, module, name) of every ``from pywgsmoke... import name`` in a script."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pywgsmoke"):
            found += [(node.lineno, node.module, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, "") for alias in node.names
                      if alias.name.startswith("pywgsmoke")]
    return found


def resolves(module: str, name: str) -> bool:
    mod = importlib.import_module(module)
    if not name or hasattr(mod, name):
        return True
    try:
        importlib.import_module(f"{module}.{name}")
    except ImportError:
        return False
    return True


def test_there_are_tools_to_check():
    assert len(SCRIPTS) >= 8
    assert sum(len(package_imports(p)) for p in SCRIPTS) >= 10


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_every_package_name_a_tool_imports_exists(script):
    missing = [f"{script.name}:{line}: {module}.{name}"
               for line, module, name in package_imports(script) if not resolves(module, name)]
    assert not missing, missing


def test_the_check_catches_a_missing_name(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def main():\n    from pywgsmoke.sim import no_such_name\n")
    ((line, module, name),) = package_imports(bad)
    assert (line, module, name) == (2, "pywgsmoke.sim", "no_such_name")
    assert not resolves(module, name)


@pytest.mark.parametrize("script", [p for p in SCRIPTS if "argparse" in p.read_text()],
                         ids=lambda p: p.name)
def test_every_tool_answers_help(script):
    out = subprocess.run([sys.executable, str(script), "--help"], capture_output=True,
                         text=True, timeout=300, cwd=TOOLS.parent)
    assert out.returncode == 0, out.stderr
    assert "usage:" in out.stdout


def load_tool(name: str):
    spec = importlib.util.spec_from_file_location(name, TOOLS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_look_targets_reads_a_known_picture():
    # A disc of smoke with an edge ramping over 6 px, a small detached disc, a dark wall.
    import numpy as np

    targets = load_tool("look_targets")
    h, w = 120, 200
    yy, xx = np.mgrid[:h, :w]
    r = np.hypot(xx - 70, yy - 60)
    matte = np.clip((40 - r) / 7.5 + 0.5, 0, 1)  # 0.1 to 0.9 over 6 px

    def picture(matte):
        return np.repeat((60 + 150 * matte).astype(np.uint8)[..., None], 3, axis=2)

    assert abs(targets.measure(picture(matte), matte)["edge_width_px"] - 6.0) < 0.5
    matte = np.maximum(matte, (np.hypot(xx - 160, yy - 60) < 8).astype(float))
    rgb = picture(matte)
    m = targets.measure(rgb, matte)
    assert len(m["blobs"]) == 1 and 0.85 < m["blobs"][0]["circularity"] < 1.15
    assert m["local_rms"] < 2.5  # smooth (a ramp of 20 levels a px at the edge): no detail
    assert abs(m["smoke_share"] - (np.pi * 41.5**2 + np.pi * 8**2) / (h * w)) < 0.002
    assert m["share_at_235"] == 0.0 and m["luma_percentiles"][2] <= 210
    met = {words: ok for words, _, _, _, ok in targets.check(m)}
    assert set(met) == {words for _, _, words in targets.TARGETS.values()}
    # A soft round disc: a sharp enough edge and round blobs, no detail, no dark core.
    assert met["edge width px"] and not met["luma rms around its 3x3 mean"]
    assert not met["detached blobs of circularity > 0.7"] and met["smoke share of the frame"]
