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
