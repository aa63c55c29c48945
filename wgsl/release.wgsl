// Freeing a slot, shared by the stages that kill particles (grid_particle_divide and its
// counting twin, simulate_particle). Here the slot is only marked: dead.wgsl returns the
// marked slots to DeadList at the end of the step, in slot order, so which slot the next
// emission reuses does not depend on the order the killing invocations happened to run in.
// The including file declares `released` as read_write storage; the caller also sets the
// slot's lifetime to 0 (through whichever view of ParticlePool it holds).

fn release_slot(slot: u32) {
    released[slot] = 1u;
}
