"""The bitonic sort's dispatch plan (no GPU): structure, printing, and a numpy run of the
network it describes, which must sort any length with the out-of-range compares skipped."""

import numpy as np
import pytest

from pywgsmoke.gpu import sort
from pywgsmoke.gpu.sort import BLOCK, THREADS, format_plan, plan


def stages_of(n):
    return max(n - 1, 0).bit_length()


def network(n):
    """(stage, distance, flip) of every compare step the plan for n does, in order."""
    return [
        (s.stage if s.kernel != "sort_particle_local" else None, d, f)
        for s in plan(n)
        for d, f in zip(s.distances, s.flips, strict=True)
    ]


def expected_network(stages):
    out = []
    for stage in range(1, stages + 1):
        out.append((stage, 1 << (stage - 1), True))
        out += [(stage, 1 << d, False) for d in range(stage - 2, -1, -1)]
    return out


@pytest.mark.parametrize("n", [0, 1])
def test_nothing_to_do_for_zero_or_one(n):
    assert plan(n) == []
    assert "0 dispatches" in format_plan(n)


@pytest.mark.parametrize("n", [2, 3, 511, 512, 513, 4096, 4097, 1 << 20, (1 << 20) + 7])
def test_compare_steps_are_the_full_network(n):
    stages = stages_of(n)
    steps = plan(n)
    total = sum(len(s.distances) for s in steps)
    assert total == stages * (stages + 1) // 2
    got = network(n)
    want = expected_network(stages)
    # the local kernel does whole stages; its stage field is the last one it does
    assert [(d, f) for _, d, f in got] == [(d, f) for _, d, f in want]
    for (stage, _, _), (want_stage, _, _) in zip(got, want, strict=True):
        if stage is not None:
            assert stage == want_stage


@pytest.mark.parametrize("n", [512, 513, 4096, 1 << 20])
def test_kernels_split_the_work_as_the_report_says(n):
    steps = plan(n)
    stages = stages_of(n)
    assert steps[0].kernel == "sort_particle_local"
    assert steps[0].stage == min(stages, 9)
    assert [s.kernel for s in steps].count("sort_particle_local") == 1
    inner = [s for s in steps if s.kernel == "sort_particle_local_inner"]
    assert [s.stage for s in inner] == list(range(10, stages + 1))
    for s in inner:
        assert s.distances == (256, 128, 64, 32, 16, 8, 4, 2, 1)
        assert not any(s.flips)
    for s in steps:
        if s.kernel == "sort_particle":
            assert 1 <= len(s.distances) <= 4
            assert min(s.distances) >= BLOCK // 2
            assert min(s.distances) >= BLOCK  # stronger: anything smaller is local_inner's
            assert list(s.distances) == sorted(s.distances, reverse=True)
            # only the first step of a stage is a flip
            assert s.flips[1:] == (False,) * (len(s.flips) - 1)
            assert s.flips[0] == (s.distances[0] == 1 << (s.stage - 1))


def test_plan_for_a_million_in_numbers():
    steps = plan(1 << 20)
    assert len([s for s in steps if s.kernel == "sort_particle"]) == 21
    assert len(steps) == 1 + 21 + 11
    assert steps[0].workgroups == (1 << 20) // BLOCK
    # a 4-step dispatch: one invocation per 16 elements
    wide = [s for s in steps if s.kernel == "sort_particle" and len(s.distances) == 4]
    assert wide and all(s.workgroups == (1 << 20) // 16 // THREADS for s in wide)


def test_format_plan_is_one_line_per_dispatch():
    text = format_plan(4097)
    lines = text.splitlines()
    steps = plan(4097)
    assert len(lines) == 2 + len(steps)
    assert "n=4097" in lines[0] and "2^13" in lines[0]
    for line, s in zip(lines[2:], steps, strict=True):
        assert s.kernel in line and str(s.workgroups) in line
    assert "4096F" in text  # the flip of the last stage


def test_negative_n_is_rejected():
    with pytest.raises(ValueError, match="-1"):
        plan(-1)


def run_network_numpy(keys, steps):
    """The plan's compares on the CPU: minimum to the lower index, partner >= n skipped."""
    keys = keys.copy()
    n = keys.size
    idx = np.arange(n)
    for s in steps:
        if s.kernel == "sort_particle_local":
            pairs = sort._stage_steps  # local kernel: whole stages 1 .. s.stage
            seq = [p for st in range(1, s.stage + 1) for p in pairs(st)]
        else:
            seq = list(zip(s.distances, s.flips, strict=True))
        for dist, flip in seq:
            if flip:
                block = 2 * dist
                lo = idx[(idx % block) < dist]
                hi = lo - lo % block + block - 1 - lo % block
            else:
                lo = idx[(idx // dist) % 2 == 0]
                hi = lo + dist
            ok = hi < n
            lo, hi = lo[ok], hi[ok]
            a, b = keys[lo], keys[hi]
            keys[lo], keys[hi] = np.minimum(a, b), np.maximum(a, b)
    return keys


@pytest.mark.parametrize("n", [2, 3, 5, 100, 511, 513, 1000, 1025, 3000, 4097, 9999])
def test_the_network_sorts_any_length_without_padding(n):
    rng = np.random.default_rng(n)
    keys = rng.integers(0, 50, n).astype(np.uint32)
    keys[rng.integers(0, n, max(n // 10, 1))] = 0xFFFFFFFF
    np.testing.assert_array_equal(run_network_numpy(keys, plan(n)), np.sort(keys))


def test_a_wrong_network_is_caught():
    # the check above must be able to fail: drop the last step of the plan
    n = 1025
    keys = np.arange(n, dtype=np.uint32)[::-1].copy()
    steps = plan(n)
    broken = steps[:-1]
    assert not np.array_equal(run_network_numpy(keys, broken), np.sort(keys))


def touched_by(step, workgroups, n):
    """Which elements below n a global dispatch's invocations hold (as sort.wgsl does)."""
    group_log2 = 4 if len(step.distances) == 4 else 3
    d0_log2 = step.dist_log2 + 1 - group_log2
    g = np.arange(workgroups * THREADS)
    low = g & ((1 << d0_log2) - 1)
    base = (g >> d0_log2) << (step.dist_log2 + 1)
    touched = np.zeros(n, bool)
    for m in range(1 << group_log2):
        upper = m >= (1 << (group_log2 - 1))
        off = np.where(step.flips[0] and upper, (1 << d0_log2) - 1 - low, low)
        pos = base + off + (m << d0_log2)
        touched[pos[pos < n]] = True
    return touched


@pytest.mark.parametrize("n", [2, 513, 1025, 3000, 70001, 1 << 17])
def test_workgroups_cover_every_element_and_no_more(n):
    for s in plan(n):
        if s.kernel != "sort_particle":
            assert s.workgroups == -(-n // BLOCK)
            continue
        assert touched_by(s, s.workgroups, n).all(), (n, s)
        assert not touched_by(s, s.workgroups - 1, n).all(), (n, s)


def test_later_stages_are_skipped_for_small_counts():
    big = plan(1 << 16)
    for s in big:
        if s.kernel != "sort_particle_local" and (1 << (s.stage - 1)) >= 700:
            assert s.workgroups_for(700) == 0
    assert big[0].workgroups_for(700) == 2
    assert big[0].workgroups_for(1) == 0
