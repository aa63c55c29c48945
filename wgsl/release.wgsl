// Freeing a slot, shared by the stages that kill particles (grid_particle_divide and its
// counting twin, simulate_particle). Here the slot is only marked: dead.wgsl returns the
// marked slots to DeadList at the end of the step, in slot order, so which slot the next
// emission reuses does not depend on the order the killing invocations happened to run in.
// The including file declares `pool` and `released` as read_write storage.

fn release_slot(slot: u32) {
    pool[slot].lifetime = 0.0;
    released[slot] = 1u;
}
