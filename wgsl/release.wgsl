// Returning a slot to DeadList, shared by the stages that kill particles
// (grid_particle_divide, simulate_particle). The including file declares `pool`, `dead_list`
// and `counters` as read_write storage.

fn release_slot(slot: u32) {
    pool[slot].lifetime = 0.0;
    let at = atomicAdd(&counters.dead, 1u);
    dead_list[at] = slot;
    atomicAdd(&counters.killed, 1u);
}
