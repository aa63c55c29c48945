// Freeing a slot, shared by the stages that kill particles (grid_particle_divide and its
// counting twin, simulate_particle). Here the slot is only marked, a bit per slot:
// dead.wgsl returns the marked slots to DeadList at the end of the step, in slot order, so
// which slot the next emission reuses does not depend on the order the killing invocations
// happened to run in. The including file declares `released` (array<atomic<u32>>, slot s at
// bit s % 32 of word s / 32, all zero between steps); the caller also sets the slot's lifetime
// to 0 (through whichever view of ParticlePool it holds).

fn release_slot(slot: u32) {
    atomicOr(&released[slot >> 5u], 1u << (slot & 31u));
}
