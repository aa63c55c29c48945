"""The source distribution is complete: it holds every file of the checkout, and pytest run
from the unpacked archive collects the whole suite and passes tests that read the examples,
the docs README links to and the shaders."""

import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent

BUILD = "import sys; from setuptools import build_meta; print(build_meta.build_sdist(sys.argv[1]))"


IGNORED = (".venv", "*.egg-info", "__pycache__", "build", "dist", ".pytest_cache",
           ".ruff_cache", "output", ".git")


def tracked_files():
    """The checkout's tracked files, as a fresh clone has them (not what a user's commands
    left beside them, a smoke.mp4); None outside a git checkout."""
    r = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--cached"], capture_output=True,
                       text=True)
    if r.returncode != 0:
        return None  # an unpacked sdist itself
    return {line for line in r.stdout.splitlines() if line and (ROOT / line).is_file()}


def clean_copy(dest: Path) -> Path:
    # setuptools adds the files of an old egg-info's SOURCES.txt to a new sdist: build from
    # a copy without one, as a fresh clone would.
    files = tracked_files()
    if files is None:
        shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(*IGNORED))
        return dest
    for name in files:
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, dest / name)
    return dest


@pytest.mark.slow
def test_sdist_is_the_checkout_and_its_tests_pass(device, tmp_path):
    tree = clean_copy(tmp_path / "tree")
    r = subprocess.run([sys.executable, "-c", BUILD, str(tmp_path / "dist")], cwd=tree,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    archive = tmp_path / "dist" / r.stdout.strip().splitlines()[-1]
    with tarfile.open(archive) as tar:
        names = tar.getnames()
        tar.extractall(tmp_path / "unpacked", filter="data")
    top = names[0].split("/")[0]
    inside = {n.split("/", 1)[1] for n in names if "/" in n}
    for required in ("tests/conftest.py", "tests/sph_reference.py", "tests/groups.py",
                     "tests/references.py", "tests/reference/plume_default.png",
                     "examples/default.toml", "examples/notebook.ipynb", "docs/physics.md",
                     "docs/images/smoke.png", "tools/update_references.py", "tools/setup.sh",
                     "wgsl/sim/common.wgsl", ".ci/run", "LICENSE"):
        assert required in inside, f"{required} missing from the sdist"
    tracked = tracked_files()
    if tracked is not None:
        missing = tracked - inside - {".gitignore"}
        assert not missing, f"tracked files missing from the sdist: {sorted(missing)[:10]}"
    assert not [n for n in inside if "__pycache__" in n or n.endswith(".pyc")]

    # The metadata PyPI shows.
    from email.parser import Parser

    import pywgsmoke

    info = Parser().parsestr((tmp_path / "unpacked" / top / "PKG-INFO").read_text())
    assert info["Version"] == pywgsmoke.__version__
    assert info["Author"] == "pywgsmoke developers"
    assert "sph" in info["Keywords"].split(",")
    urls = dict(u.split(", ", 1) for u in info.get_all("Project-URL"))
    assert urls["Homepage"] == "https://github.com/pywgsmoke/pywgsmoke"
    assert urls["Issues"].startswith("https://github.com/pywgsmoke/pywgsmoke/")
    classifiers = info.get_all("Classifier")
    assert "Environment :: GPU" in classifiers and len(classifiers) > 8
    assert info["Description-Content-Type"] == "text/markdown"
    assert info.get_payload().startswith("# pywgsmoke")  # README as the long description

    src = tmp_path / "unpacked" / top
    where = subprocess.run([sys.executable, "-c", "import pywgsmoke; print(pywgsmoke.__file__)"],
                           cwd=src, capture_output=True, text=True)
    assert Path(where.stdout.strip()).is_relative_to(src)  # the tests below test the sdist
    pytest = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
    r = subprocess.run([*pytest, "--collect-only"], cwd=src, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout[-3000:]
    summary = r.stdout.strip().splitlines()[-1]
    assert " tests collected" in summary and "error" not in summary, summary
    # Tests that read the examples, README's link targets (docs/, examples/) and the shaders.
    r = subprocess.run([*pytest, "tests/test_scenefile.py", "tests/test_package.py",
                        "tests/test_layout.py"], cwd=src, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout[-3000:]
    assert " passed" in r.stdout and "failed" not in r.stdout and "skipped" not in r.stdout


def test_the_packages_list_names_every_folder_of_code_and_shaders():
    # A folder missing from [tool.setuptools] packages is left out of the wheel, though a
    # checkout (and the sdist) still has it.
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    code = {".".join(p.parent.relative_to(ROOT).parts)
            for p in (ROOT / "pywgsmoke").rglob("__init__.py")}
    shaders = {".".join(("pywgsmoke", *d.relative_to(ROOT).parts))
               for d in {p.parent for p in (ROOT / "wgsl").rglob("*.wgsl")}}
    assert "pywgsmoke.sim" in code and "pywgsmoke.wgsl.sim.sph.lanes" in shaders
    assert code | shaders == listed
