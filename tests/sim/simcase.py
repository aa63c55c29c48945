"""What the simulation's stage tests share: small simulations on the report's model, particle
blocks at rest density, and the one comparison of a GPU step with the float64 reference."""

from __future__ import annotations

import numpy as np
import sph_reference as ref

from pywgsmoke import SimParams, Simulation

#: No emission, no obstacles: the stage under test sees only the particles it is given.
QUIET = dict(emit_rate=0.0, spheres=())
#: A wide_cell no cell reaches: every density group is a narrow one.
NO_WIDE = 1 << 30
#: Both SPH paths (SimParams.sph_path).
PATHS = ("plain", "lanes")


def make(device, sph_path: str = "lanes", **kw) -> Simulation:
    """A Simulation of the report's model (quiet, 1024 slots) on ``sph_path``; ``kw`` overrides
    fields (``wide_cell``: cells of that many particles or more get wide density groups)."""
    params = SimParams.report_model(**{"max_particles": 1024, "sph_path": sph_path, **QUIET,
                                     **kw})
    return Simulation(params, device=device)


def block(sim, n=400, seed=1, speed=0.05):
    """``n`` particles at random in a cube at the report's number density in the middle of the
    domain, with random velocities of about ``speed`` m/s and 10 s to live."""
    center = np.add(sim.params.domain_min, sim.params.domain_max) / 2
    pos = ref.random_block(n, sim.params, center, seed)
    rng = np.random.default_rng(seed + 100)
    vel = (rng.standard_normal((n, 3)) * speed).astype(np.float32)
    life = np.full(n, 10.0, np.float32)
    return pos, vel, life


def by_slot(state) -> dict[str, np.ndarray]:
    """A ParticleState's arrays ordered by slot (set_particles puts particle i in slot i)."""
    order = np.argsort(state.index)
    return {name: getattr(state, name)[order] for name in state.__dataclass_fields__}


def step_once(sim, pos, vel, life, dt: float = 1e-4) -> dict[str, np.ndarray]:
    """Set the particles, run one step and read them back by slot."""
    sim.set_particles(pos, vel, life)
    sim.step(dt=dt)
    return by_slot(sim.read_particles())


def assert_sph_matches_reference(got: dict, pos, vel, params, *, density_rtol=2e-5,
                                 force_atol=2e-4) -> dict[str, np.ndarray]:
    """The density (eq. 2), pressure (eq. 6) and internal force (eqs. 5, 8) a step computed
    from ``pos``/``vel`` against the float64 reference; returns the reference's arrays. The
    force is compared to ``force_atol`` of its largest magnitude."""
    rho = ref.density(pos, params)
    np.testing.assert_allclose(got["density"], rho, rtol=density_rtol)
    prs = ref.pressure(rho, params)
    np.testing.assert_allclose(got["pressure"], prs, rtol=1e-4, atol=1e-5)
    force = ref.internal_force(pos, vel, rho, prs, params)
    scale = np.abs(force).max()
    assert scale > 0, "a test of the force needs particles within h of each other"
    np.testing.assert_allclose(got["force"], force, rtol=0, atol=force_atol * scale)
    return {"density": rho, "pressure": prs, "force": force}


def group_lists(sim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lane path's three lists of density groups (order_copy.wgsl), each sorted: the
    groups of more than GROUP_SIZE, those of at most GROUP_SIZE, the wide ones."""
    c = sim.read_counters()
    n = sim.capacity
    listed = sim.read_buffer("groups", np.uint32)
    return (np.sort(listed[:int(c["groups"])]), np.sort(listed[n - int(c["four_groups"]):n]),
            np.sort(listed[n:n + int(c["wide_groups"])]))


def dense_groups_of(sim) -> tuple[np.ndarray, int]:
    """(the first sorted index of every density group, narrow then wide; how many of them
    went to the force pass's grid search)."""
    eight, four, wide = group_lists(sim)
    return np.concatenate([eight, four, wide]), int(sim.read_counters()["dense_groups"])
