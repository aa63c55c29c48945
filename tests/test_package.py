"""The package as a user meets it: help(pywgsmoke) and its example, README's links."""

import re
import textwrap
from pathlib import Path

import pytest

import pywgsmoke

ROOT = Path(__file__).parent.parent
REPO = "pywgsmoke/pywgsmoke"


@pytest.mark.slow
def test_module_docstring_names_the_parts_and_its_example_runs(device):
    doc = pywgsmoke.__doc__
    for name in ("Simulation", "Renderer", "scenefile", "SimParams", "notebook"):
        assert name in doc
    lines = []
    for line in doc.split("::\n\n", 1)[1].splitlines():
        if line and not line.startswith("    "):
            break  # the end of the indented block
        lines.append(line)
    example = textwrap.dedent("\n".join(lines))
    assert "from pywgsmoke import Renderer, Simulation, scenefile" in example
    out = []
    exec(compile(example, "pywgsmoke.__doc__", "exec"), {"print": lambda *a: out.append(a)})
    assert out and out[0][0] > 0 and out[0][1] == "particles, mean density"


def test_readme_links_survive_on_pypi():
    text = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    assert links
    for link in links:
        assert link.startswith("https://"), f"relative link {link!r} breaks on PyPI"
        for prefix in (f"https://github.com/{REPO}/blob/main/",
                       f"https://github.com/{REPO}/tree/main/",
                       f"https://raw.githubusercontent.com/{REPO}/main/"):
            if link.startswith(prefix):
                path = link[len(prefix):].split("#")[0]
                assert (ROOT / path).exists(), f"{link} names a file the checkout lacks"
    images = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", text)
    assert images and all(i.startswith(f"https://raw.githubusercontent.com/{REPO}/main/")
                          for i in images)


def test_readme_scene_files_are_valid():
    import tomllib

    from pywgsmoke import scenefile

    blocks = re.findall(r"```toml\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2
    for block in blocks:
        scenefile.parse(tomllib.loads(block), "README.md")
