"""The fast lane, `pytest -m "not slow"`, keeps tests of every test module, so a quick run
still touches every part of the package; the full run (README's `pytest`) runs the slow ones
too."""

from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent


def test_every_test_module_keeps_tests_in_the_fast_lane(request):
    roots = {Path(arg.split("::")[0]).resolve() for arg in request.config.args}
    if not roots <= {TESTS, TESTS.parent}:
        pytest.skip("a run of chosen tests: the lanes are a property of the whole suite")
    on_disk = {p.resolve() for p in TESTS.rglob("test_*.py")}
    collected = request.session.items
    fast = {Path(str(item.fspath)).resolve() for item in collected
            if item.get_closest_marker("slow") is None}
    missing = sorted(str(p.relative_to(TESTS)) for p in on_disk - fast)
    assert not missing, f"test modules with no test outside the slow lane: {missing}"
    slow = [item for item in collected if item.get_closest_marker("slow") is not None]
    if request.config.getoption("markexpr") == "not slow":
        assert not slow  # the fast lane runs none of them
