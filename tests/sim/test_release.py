"""Slots released during a step (expired, or outside the grid) go back to DeadList at its end,
in slot order, whatever order the GPU's invocations ran in."""

import numpy as np
from simcase import make

from pywgsmoke.sim.layout import PARTICLE_DTYPE


def test_expired_particles_return_to_deadlist(device):
    sim = make(device)
    pos = np.array([[0.0, 0.5, 0.0], [0.3, 0.5, 0.3]], np.float32)
    sim.set_particles(pos, np.zeros((2, 3)), np.array([0.004, 1.0]))
    sim.step(dt=0.005)
    s = sim.read_particles()
    assert s.index.tolist() == [1]
    c = sim.read_counters()
    assert c["dead"] == sim.capacity - 1 and c["killed"] == 1
    dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
    assert dead[-1] == 0  # the freed slot is on top of the stack: the next one handed out


def test_released_slots_return_in_slot_order_over_a_big_pool(device):
    # 20 000 slots: 625 words of release marks, three a return invocation (dead.wgsl), with
    # deaths by lifetime (simulate_particle) and by leaving the domain (grid divide) in
    # words of every kind (none, some, all 32 marked).
    n = 20_000
    sim = make(device, max_particles=n)
    p = sim.params
    rng = np.random.default_rng(3)
    pos = rng.uniform(p.domain_min, p.domain_max, (n, 3)).astype(np.float32)
    life = np.full(n, 10.0, np.float32)
    expire = rng.random(n) < 0.2
    expire[64:96] = True  # a whole word
    expire[96:128] = False
    life[expire] = 0.001
    outside = ~expire & (rng.random(n) < 0.05)
    pos[outside, 0] = p.domain_max[0] + 1.0
    sim.set_particles(pos, np.zeros((n, 3)), life)
    sim.step(dt=0.005)
    gone = np.flatnonzero(expire | outside)
    c = sim.read_counters()
    assert c["dead"] == c["killed"] == len(gone)
    np.testing.assert_array_equal(sim.read_buffer("dead_list", np.uint32, len(gone)), gone)
    assert not sim.read_buffer("released", np.uint32).any()  # clear for the next step
    assert sorted(sim.read_particles().index.tolist()) == sorted(set(range(n)) - set(gone))
    # A second death goes on top of the stack (the next slot handed out).
    keep = int(sim.read_particles().index[10])
    state = sim.read_buffer("pool", PARTICLE_DTYPE)
    state["lifetime"][keep] = 0.001
    sim.device.queue.write_buffer(sim.buffers["pool"], 0, state.tobytes())
    sim.step(dt=0.005)
    c = sim.read_counters()
    assert c["dead"] == len(gone) + 1
    dead = sim.read_buffer("dead_list", np.uint32, int(c["dead"]))
    np.testing.assert_array_equal(dead[:-1], gone)
    assert dead[-1] == keep
